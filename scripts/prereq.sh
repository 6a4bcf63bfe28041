# Shared by scripts/run.sh and scripts/test.sh (sourced): installs the build prerequisites.
#
# bindgen (in fmi-sys, under the `fmi` import crate) loads libclang at build time through
# clang-sys, which looks for `libclang.so`, `libclang-<ver>.so` or `libclang.so.<ver>` /
# `libclang-<ver>.so.<n>` in LIBCLANG_PATH, `llvm-config --libdir` and the system library
# directories. `libclang-cpp.so.*` (the C++ interface, present on many machines with LLVM) is a
# different library and does not satisfy it, so it must not count.

# Prints the path of a libclang that clang-sys would load, or nothing.
vbi_find_libclang() {
  local dirs=() d f base
  [ -n "${LIBCLANG_PATH:-}" ] && dirs+=("$LIBCLANG_PATH")
  if command -v llvm-config >/dev/null 2>&1; then dirs+=("$(llvm-config --libdir 2>/dev/null)"); fi
  dirs+=(/usr/lib/llvm-*/lib /usr/local/llvm*/lib /usr/lib /usr/lib64 /usr/local/lib /usr/local/lib64 \
         /usr/lib/x86_64-linux-gnu /lib/x86_64-linux-gnu /usr/lib/aarch64-linux-gnu /lib/aarch64-linux-gnu)
  for d in "${dirs[@]}"; do
    [ -d "$d" ] || continue
    for f in "$d"/libclang.so "$d"/libclang-*.so "$d"/libclang.so.* "$d"/libclang-*.so.*; do
      [ -e "$f" ] || continue
      base=${f##*/}
      case "$base" in libclang-cpp*) continue ;; esac
      echo "$f"; return 0
    done
  done
  return 0
}

# Prints the path of a headless Chromium that `vbi assess --pdf` and the browser test would run
# (the names vbi_report::pdf looks for, in its order), or fails.
vbi_find_chromium() {
  local b
  if [ -n "${VBI_CHROMIUM:-}" ] && [ -x "$VBI_CHROMIUM" ]; then echo "$VBI_CHROMIUM"; return 0; fi
  for b in chromium-headless-shell chromium chromium-browser google-chrome; do
    if command -v "$b" >/dev/null 2>&1; then command -v "$b"; return 0; fi
  done
  return 1
}

vbi_as_root() { if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi; }

vbi_apt_updated=0
vbi_apt_install() {
  if [ "$vbi_apt_updated" = 0 ]; then vbi_as_root apt-get update -qq; vbi_apt_updated=1; fi
  vbi_as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null
}

vbi_prereqs() {
  if [ -z "$(vbi_find_libclang)" ]; then
    echo "== installing libclang-dev (bindgen in fmi-sys loads libclang; none found)"
    vbi_apt_install libclang-dev
    if [ -z "$(vbi_find_libclang)" ]; then
      echo "error: libclang-dev is installed but no libclang.so was found; set LIBCLANG_PATH" >&2
      return 1
    fi
  fi
  if ! command -v nm >/dev/null 2>&1; then
    echo "== installing binutils (nm, used by the symbol-export tests)"
    vbi_apt_install binutils
  fi
}

# The tests' extra prerequisite (scripts/test.sh only): the report's browser test
# (tests/python/test_report_browser.py) and `vbi assess --pdf` run a headless Chromium; where none
# can be installed the test says so and is skipped.
vbi_browser_prereq() {
  if ! vbi_find_chromium >/dev/null; then
    echo "== installing chromium-headless-shell (the report's browser test and --pdf)"
    vbi_apt_install chromium-headless-shell || echo "warning: chromium-headless-shell could not be installed: the browser test of the report will be skipped" >&2
  fi
}
