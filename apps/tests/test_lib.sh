# Sourced by the programs' shell tests: a temporary folder removed at exit, fail(), and the skip
# (exit 77) of a test whose plots need Debian's matplotlib and numpy under /usr/bin/python3.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
need_matplotlib() {
  if ! /usr/bin/python3 -c "import matplotlib, numpy" 2> /dev/null; then
    echo "SKIP: no matplotlib/numpy for /usr/bin/python3 (scripts/setup.sh installs them)"
    exit 77
  fi
}
