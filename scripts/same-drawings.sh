#!/usr/bin/env bash
# Compares two sets written by scripts/drawings.sh: the same files, each byte for byte
# the same, but for JSON timings (`timings_ms`, removed before comparing), PDF creation
# dates, and PNGs (compared by their decoded pixels). Prints each difference and exits 1
# if there is one.
#
#   scripts/same-drawings.sh /tmp/drawings-old /tmp/drawings-new
set -uo pipefail
a=$1; b=$2
python3 - "$a" "$b" <<'PY'
import json, os, re, sys, zlib, struct
a, b = sys.argv[1], sys.argv[2]
def norm_json(x):
    if isinstance(x, dict):
        return {k: norm_json(v) for k, v in x.items() if k != "timings_ms"}
    if isinstance(x, list):
        return [norm_json(v) for v in x]
    return x
def png_pixels(path):
    data = open(path, "rb").read()
    chunks, i = [], 8
    head = None
    while i < len(data):
        n, = struct.unpack(">I", data[i:i+4]); kind = data[i+4:i+8]
        body = data[i+8:i+8+n]; i += 12 + n
        if kind == b"IHDR": head = body
        if kind == b"IDAT": chunks.append(body)
    return head, zlib.decompress(b"".join(chunks))
def content(path):
    if path.endswith(".json"):
        return norm_json(json.load(open(path)))
    if path.endswith(".png"):
        return png_pixels(path)
    raw = open(path, "rb").read()
    if path.endswith(".pdf"):
        raw = re.sub(rb"/(CreationDate|ModDate) ?\([^)]*\)", b"", raw)
    return raw
names_a, names_b = set(os.listdir(a)), set(os.listdir(b))
bad = 0
for n in sorted(names_a ^ names_b):
    print(f"only in {'first' if n in names_a else 'second'}: {n}"); bad += 1
for n in sorted(names_a & names_b):
    if content(os.path.join(a, n)) != content(os.path.join(b, n)):
        print(f"differs: {n}"); bad += 1
print(f"{len(names_a & names_b)} files compared, {bad} differences")
sys.exit(1 if bad else 0)
PY
