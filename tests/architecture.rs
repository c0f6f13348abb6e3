//! The shape of `src/`: the modules import one another without a circle, the stage
//! folders stay in the order the data flows, and no function outgrows a screen.
//!
//! Read from the source files themselves: a module's imports are the `crate::`,
//! `super::`, `self::` and child-module paths in its code (comments and `#[cfg(test)]`
//! modules left out), each resolved to the deepest module it names.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The top-level modules from the lowest to the highest: each may import only from
/// those before it.
const LAYERS: &[&str] = &[
    "util",
    "error",
    "mesh",
    "camera",
    "drawing",
    "lines",
    "model",
    "instructions",
    "output",
    "gpu",
    "inspect",
    "view",
];

/// The longest function allowed in `src/` outside tests, in lines.
const MAX_FUNCTION_LINES: usize = 150;

/// Every `.rs` file of the library (not the binary), with its module path (`mesh::bvh`).
fn library_modules() -> BTreeMap<String, PathBuf> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = BTreeMap::new();
    let mut stack = vec![src.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let rel = path.strip_prefix(&src).unwrap().to_path_buf();
            if rel.starts_with("bin") {
                continue;
            }
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let mut parts: Vec<String> = rel
                    .with_extension("")
                    .iter()
                    .map(|s| s.to_string_lossy().into_owned())
                    .collect();
                if parts.last().is_some_and(|l| l == "mod" || l == "lib") {
                    parts.pop();
                }
                out.insert(parts.join("::"), path);
            }
        }
    }
    out
}

/// `text` without comments, string literals and its `#[cfg(test)]` items, each line
/// left out as an empty one (so line numbers stay).
fn code_of(text: &str) -> String {
    let mut out = String::new();
    let mut skip_depth: Option<i32> = None;
    let mut depth = 0i32;
    let mut pending_test = false;
    for line in text.lines() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("//") {
            out.push('\n');
            continue;
        }
        let code = strip_strings(line);
        if trimmed.starts_with("#[cfg(test)]") {
            pending_test = true;
            out.push('\n');
            continue;
        }
        let opens = code.matches('{').count() as i32;
        let closes = code.matches('}').count() as i32;
        if pending_test && skip_depth.is_none() {
            pending_test = false;
            if opens > closes {
                skip_depth = Some(depth);
            } else {
                // A one-line test item (`mod test_rng;`, a `use`).
                out.push('\n');
                continue;
            }
        }
        depth += opens - closes;
        if let Some(d) = skip_depth {
            if depth <= d {
                skip_depth = None;
            }
            out.push('\n');
            continue;
        }
        out.push_str(&code);
        out.push('\n');
    }
    out
}

/// A line with its string and char literals emptied and its trailing `//` comment cut.
fn strip_strings(line: &str) -> String {
    let mut out = String::new();
    let mut chars = line.chars().peekable();
    let mut in_str = false;
    while let Some(c) = chars.next() {
        if in_str {
            match c {
                '\\' => {
                    chars.next();
                }
                '"' => {
                    in_str = false;
                    out.push('"');
                }
                _ => {}
            }
        } else if c == 'r'
            && !out.ends_with(|p: char| p.is_alphanumeric() || p == '_')
            && matches!(chars.peek(), Some('#') | Some('"'))
        {
            // A raw string: r"…", r#"…"#, skipped to its closing quote and hashes.
            let hashes = chars.clone().take_while(|&d| d == '#').count();
            let mut probe = chars.clone().skip(hashes);
            if probe.next() != Some('"') {
                out.push(c);
                continue;
            }
            for _ in 0..=hashes {
                chars.next();
            }
            let close: String = std::iter::once('"')
                .chain("#".repeat(hashes).chars())
                .collect();
            let mut body = String::new();
            for d in chars.by_ref() {
                body.push(d);
                if body.ends_with(&close) {
                    break;
                }
            }
            out.push_str("\"\"");
        } else if c == '"' {
            in_str = true;
            out.push('"');
        } else if c == '/' && chars.peek() == Some(&'/') {
            break;
        } else if c == '\'' {
            // A char literal ('{', '"', '\n') or a lifetime ('a).
            let rest: String = chars.clone().take(3).collect();
            let literal = rest.starts_with('\\') || rest.chars().nth(1) == Some('\'');
            if literal {
                for d in chars.by_ref() {
                    if d == '\'' {
                        break;
                    }
                }
                out.push_str("' '");
            } else {
                out.push(c);
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// The paths in `code` that start at `crate`, `super`, `self` or one of `children`,
/// expanded through `use` groups (`use crate::{a::b, c}` gives `crate::a::b` and
/// `crate::c`).
fn paths_in(code: &str, children: &BTreeSet<String>) -> Vec<Vec<String>> {
    let tokens = tokenize(code);
    let mut out = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        let starts = (i == 0 || tokens[i - 1] != "::")
            && (matches!(tokens[i].as_str(), "crate" | "super" | "self")
                || children.contains(&tokens[i]))
            && tokens.get(i + 1).is_some_and(|t| t == "::");
        if starts {
            let (paths, next) = expand(&tokens, i, Vec::new());
            out.extend(paths);
            i = next;
        } else {
            i += 1;
        }
    }
    out
}

/// The path (or `use` tree) starting at `tokens[i]`, each branch prefixed by `prefix`;
/// and the index after it.
fn expand(tokens: &[String], mut i: usize, mut prefix: Vec<String>) -> (Vec<Vec<String>>, usize) {
    loop {
        let t = &tokens[i];
        if t == "{" {
            let mut out = Vec::new();
            i += 1;
            while i < tokens.len() && tokens[i] != "}" {
                if tokens[i] == "," {
                    i += 1;
                    continue;
                }
                let (paths, next) = expand(tokens, i, prefix.clone());
                out.extend(paths);
                i = next;
            }
            return (out, i + 1);
        }
        if !is_ident(t) {
            return (vec![prefix], i);
        }
        prefix.push(t.clone());
        i += 1;
        if tokens.get(i).is_some_and(|t| t == "::") {
            i += 1;
        } else {
            return (vec![prefix], i);
        }
    }
}

fn is_ident(t: &str) -> bool {
    t.chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_')
}

/// Identifiers, `::` and single punctuation characters.
fn tokenize(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut chars = code.chars().peekable();
    while let Some(&c) = chars.peek() {
        if c.is_alphanumeric() || c == '_' {
            let mut word = String::new();
            while let Some(&d) = chars.peek() {
                if d.is_alphanumeric() || d == '_' {
                    word.push(d);
                    chars.next();
                } else {
                    break;
                }
            }
            out.push(word);
        } else if c == ':' {
            chars.next();
            if chars.peek() == Some(&':') {
                chars.next();
                out.push("::".into());
            } else {
                out.push(":".into());
            }
        } else {
            chars.next();
            if !c.is_whitespace() {
                out.push(c.to_string());
            }
        }
    }
    out
}

/// The child modules `code` declares (`mod x;`, `pub mod x;`, `pub(crate) mod x;`).
fn declared_children(code: &str) -> BTreeSet<String> {
    let tokens = tokenize(code);
    (0..tokens.len().saturating_sub(2))
        .filter(|&i| tokens[i] == "mod" && tokens[i + 2] == ";")
        .map(|i| tokens[i + 1].clone())
        .collect()
}

/// The module `path` (written in `module`) names: the deepest known module it goes
/// through. `None` for a path into the crate root's own re-exports.
fn resolve(
    module: &str,
    path: &[String],
    modules: &BTreeMap<String, PathBuf>,
) -> Result<String, String> {
    let mut base: Vec<String> = if module.is_empty() {
        Vec::new()
    } else {
        module.split("::").map(String::from).collect()
    };
    let mut rest = path;
    match path[0].as_str() {
        "crate" => {
            base.clear();
            rest = &path[1..];
        }
        "self" => rest = &path[1..],
        "super" => {
            while rest.first().is_some_and(|s| s == "super") {
                base.pop();
                rest = &rest[1..];
            }
        }
        _ => {}
    }
    let mut found = None;
    let mut at = base.clone();
    for seg in rest {
        at.push(seg.clone());
        if modules.contains_key(&at.join("::")) {
            found = Some(at.join("::"));
        } else {
            break;
        }
    }
    match found {
        Some(m) => Ok(m),
        None if base.is_empty() => Err(format!(
            "{module} uses `{}`, a re-export of the crate root: name the module that defines it",
            path.join("::")
        )),
        None => Ok(base.join("::")),
    }
}

/// Module → the modules it imports from (itself left out, and the crate root: `lib.rs`
/// re-exports every stage, nothing imports through it). A child's import from its
/// parent's `mod.rs` counts like any other.
fn import_graph() -> BTreeMap<String, BTreeSet<String>> {
    let modules = library_modules();
    let mut graph = BTreeMap::new();
    let mut errors = Vec::new();
    for (module, path) in &modules {
        if module.is_empty() {
            continue; // lib.rs: the facade that re-exports every stage.
        }
        let code = code_of(&std::fs::read_to_string(path).unwrap());
        let children = declared_children(&code);
        let mut deps = BTreeSet::new();
        for p in paths_in(&code, &children) {
            match resolve(module, &p, &modules) {
                Ok(dep) if dep != *module && !dep.is_empty() => {
                    deps.insert(dep);
                }
                Ok(_) => {}
                Err(e) => errors.push(e),
            }
        }
        graph.insert(module.clone(), deps);
    }
    assert!(errors.is_empty(), "{}", errors.join("\n"));
    graph
}

/// The circles of `graph`: its strongly connected components of more than one module
/// (Tarjan's algorithm), each sorted.
fn circles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct Walk<'g> {
        graph: &'g BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        on_stack: BTreeSet<&'g str>,
        out: Vec<Vec<String>>,
    }
    impl<'g> Walk<'g> {
        fn visit(&mut self, node: &'g str) {
            let i = self.index.len();
            self.index.insert(node, i);
            self.low.insert(node, i);
            self.stack.push(node);
            self.on_stack.insert(node);
            for dep in self.graph.get(node).into_iter().flatten() {
                let dep = dep.as_str();
                if !self.index.contains_key(dep) {
                    self.visit(dep);
                    let l = self.low[node].min(self.low[dep]);
                    self.low.insert(node, l);
                } else if self.on_stack.contains(dep) {
                    let l = self.low[node].min(self.index[dep]);
                    self.low.insert(node, l);
                }
            }
            if self.low[node] == self.index[node] {
                let mut component = Vec::new();
                while let Some(top) = self.stack.pop() {
                    self.on_stack.remove(top);
                    component.push(top.to_string());
                    if top == node {
                        break;
                    }
                }
                if component.len() > 1 {
                    component.sort();
                    self.out.push(component);
                }
            }
        }
    }
    let mut walk = Walk {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for node in graph.keys() {
        if !walk.index.contains_key(node.as_str()) {
            walk.visit(node);
        }
    }
    walk.out
}

#[test]
fn modules_import_one_another_without_a_circle() {
    let graph = import_graph();
    // The check sees real imports: the model reaches the stages, the stages the mesh.
    assert!(graph["model"].contains("lines::visibility"));
    assert!(graph["lines::visibility::split"].contains("lines::visibility::pass"));
    let found = circles(&graph);
    let list: Vec<String> = found.iter().map(|c| c.join(", ")).collect();
    assert!(
        found.is_empty(),
        "modules that import one another in a circle:\n{}",
        list.join("\n")
    );
}

#[test]
fn stage_folders_import_only_from_the_stages_before_them() {
    let graph = import_graph();
    let layer = |m: &str| {
        let top = m.split("::").next().unwrap();
        LAYERS
            .iter()
            .position(|l| *l == top)
            .unwrap_or_else(|| panic!("src/{top} is in no layer of tests/architecture.rs"))
    };
    let mut wrong = Vec::new();
    for (module, deps) in &graph {
        for dep in deps {
            if layer(dep) > layer(module) {
                wrong.push(format!("{module} imports {dep}"));
            }
        }
    }
    assert!(wrong.is_empty(), "upward imports:\n{}", wrong.join("\n"));
}

#[test]
fn the_checker_finds_a_circle_and_resolves_paths() {
    let graph: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec!["a", "e"]),
        ("e", vec!["d"]),
        ("f", vec![]),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_string(), v.into_iter().map(String::from).collect()))
    .collect();
    assert_eq!(circles(&graph), [vec!["a", "b", "c"], vec!["d", "e"]]);

    let code = code_of(
        "use crate::{mesh::bvh::{intersect, MeshBvh}, camera::Camera};\n\
         // use crate::view;\n\
         let s = \"crate::gpu::x\";\n\
         let t = super::pass::Pass::new();\n\
         let r = r#\"crate::view::raw \"{\" \"#;\n\
         #[cfg(test)]\n\
         mod tests {\n    use crate::output;\n}\n",
    );
    let paths: Vec<String> = paths_in(&code, &BTreeSet::new())
        .iter()
        .map(|p| p.join("::"))
        .collect();
    assert_eq!(
        paths,
        [
            "crate::mesh::bvh::intersect",
            "crate::mesh::bvh::MeshBvh",
            "crate::camera::Camera",
            "super::pass::Pass::new"
        ]
    );
}

/// The functions of `text` longer than `max` lines, as (name, first line, lines); not
/// those of its `#[cfg(test)]` items.
fn long_functions(text: &str, max: usize) -> Vec<(String, usize, usize)> {
    let code = code_of(text);
    let lines: Vec<&str> = code.lines().collect();
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let trimmed = line.trim_start();
        let Some(at) = trimmed.find("fn ") else {
            continue;
        };
        let head = &trimmed[..at];
        let is_fn = head.is_empty()
            || head
                .split_whitespace()
                .all(|w| w.starts_with("pub") || ["const", "unsafe", "async"].contains(&w));
        if !is_fn {
            continue;
        }
        let name: String = trimmed[at + 3..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        let indent = line.len() - trimmed.len();
        // The body ends at the first later line that closes at the same indent.
        let end = lines[i + 1..].iter().position(|l| {
            let t = l.trim_start();
            l.len() - t.len() == indent && t.starts_with('}')
        });
        if trimmed.trim_end().ends_with(';') {
            continue; // A declaration in a trait.
        }
        if let Some(end) = end {
            let n = end + 2;
            if n > max {
                out.push((name, i + 1, n));
            }
        }
    }
    out
}

#[test]
fn no_function_in_src_is_longer_than_a_screen() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = vec![];
    let mut stack = vec![src.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    let mut long = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        for (name, line, n) in long_functions(&text, MAX_FUNCTION_LINES) {
            let rel = file.strip_prefix(&src).unwrap().display().to_string();
            long.push(format!("src/{rel}:{line} {name}: {n} lines"));
        }
    }
    assert!(
        long.is_empty(),
        "functions over {MAX_FUNCTION_LINES} lines:\n{}",
        long.join("\n")
    );
}

#[test]
fn the_length_check_measures_functions() {
    let text = "fn short() {\n    x();\n}\n\npub(crate) fn long() {\n    a();\n    // b();\n    c();\n}\n\n\
                #[cfg(test)]\nfn helper() {\n    a();\n    b();\n    c();\n}\n\n\
                fn after_a_test_helper() {\n    let s = \"}\";\n    b();\n    c();\n}\n";
    assert_eq!(
        long_functions(text, 3),
        [
            ("long".to_string(), 5, 5),
            ("after_a_test_helper".to_string(), 18, 5)
        ]
    );
    assert!(long_functions(text, 5).is_empty());
}
