#!/usr/bin/env bash
# docs/config.md is what `gravel check --reference` prints from the key tables, and every key that
# `gravel check` prints for the configs of configs/ (and for one with every section) is in it.
GRAVEL=$1
root=$(cd "$(dirname "$0")/../.." && pwd)
source "$(dirname "$0")/lib.sh"

"$GRAVEL" check --reference > reference.md
if diff -u "$root/docs/config.md" reference.md > reference.diff; then
  echo "ok   docs/config.md is what gravel check --reference prints"
else
  fail "docs/config.md is stale: run  build/gravel check --reference > docs/config.md  (it differs from the key tables, src/config/include/gravel/config/keys.hpp):"
  head -40 reference.diff >&2
fi

# The [handoff]-only examples, with a [run] and [initial] kind = "handoff" in front so that check takes them.
configs=("$root/configs/demo.toml" "$root/configs/examples/kepler.toml" "$root/tests/data/config/all_sections.toml")
for example in "$root"/configs/examples/handoff*.toml; do
  name=$(basename "$example")
  printf '[run]\nn_steps = 1\ndt = 1\n[initial]\nkind = "handoff"\n' > "run_$name"
  cat "$example" >> "run_$name"
  configs+=("$work/run_$name")
done

for config in "${configs[@]}"; do
  name=$(basename "$config")
  if ! "$GRAVEL" check "$config" > "$name.check" 2> "$name.err"; then
    fail "gravel check $config failed: $(cat "$name.err")"
    continue
  fi
  # Every "key = value" under a [section] header of the output must be a row of that section in the docs.
  if missing=$("$PY" - "$root/docs/config.md" "$name.check" <<'PY'
import re, sys
docs, printed = open(sys.argv[1]).read(), open(sys.argv[2]).read()
documented, section = {}, None
for line in docs.splitlines():
    m = re.match(r"#+ \[\[?([a-z_.]+)\]?\]", line)
    if m:
        section = m.group(1)
        documented.setdefault(section, set())
    m = re.match(r"\| `([a-zA-Z_]+)` \|", line)
    if m and section:
        documented[section].add(m.group(1))
missing, section, count = [], None, 0
for line in printed.splitlines():
    m = re.match(r"\[([a-z_.\[\]0-9]+)\]$", line)
    if m:
        section = re.sub(r"\[\d+\]", "", m.group(1))
        continue
    m = re.match(r"([a-zA-Z_]+) = ", line)
    if m and section is not None:
        count += 1
        if m.group(1) not in documented.get(section, set()):
            missing.append(section + "." + m.group(1))
if missing or count == 0:
    print(", ".join(missing) if missing else "no keys printed")
    sys.exit(1)
print(count)
PY
  ); then
    echo "ok   $name: all $missing keys gravel check prints are in docs/config.md"
  else
    fail "$name: gravel check prints keys that docs/config.md does not list: $missing"
  fi
done
finish
