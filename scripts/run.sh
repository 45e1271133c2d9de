#!/usr/bin/env bash
# One entry point for a fresh Debian/Ubuntu machine:
#   scripts/run.sh render [render options]   renders the default scene (or the one you name)
#   scripts/run.sh test                      runs the whole test suite under the validation layer
#   scripts/run.sh bench [--quick|--report]   error against run time (see BENCHMARKS.md)
#   scripts/run.sh gallery                   renders assets/gallery/*.toml to assets/gallery/images/
#   scripts/run.sh python                    builds the Python module into target/python-venv
#   scripts/run.sh setup                     only installs and configures
# Each first installs what is missing (the Vulkan loader, lavapipe, the validation layer and
# Debian's static shaderc; for test and setup also GNU parallel and a single-node Slurm, which
# the scale-out tests run; for test and python, Python's venv), then builds with cargo.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"

packages=(mesa-vulkan-drivers libvulkan1 libvulkan-dev vulkan-validationlayers libshaderc-dev g++)
cmd=${1:-render}
case "$cmd" in
  test | setup) packages+=(parallel slurmctld slurmd slurm-client munge python3-venv) ;;
  python) packages+=(python3-venv) ;;
esac

install_missing() {
  command -v dpkg-query >/dev/null || return 0 # not Debian/Ubuntu: the README lists what to install
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "installing: ${missing[*]}" >&2
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
}

need_cargo() {
  [ -f "$HOME/.cargo/env" ] && . "$HOME/.cargo/env"
  if ! command -v cargo >/dev/null; then
    echo "error: no Rust toolchain: install Rust 1.88 or newer with rustup, then rerun $0" >&2
    exit 1
  fi
}

install_missing
need_cargo
scripts/shaderc-config.sh

# The Python module (python/): a virtual environment with maturin, NumPy and the tests' and
# notebook's packages, and the module built from this tree into it (maturin develop).
python_module() {
  local venv="${CARGO_TARGET_DIR:-$root/target}/python-venv"
  [ -x "$venv/bin/python" ] || python3 -m venv "$venv"
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    "maturin>=1.5,<2" "numpy>=1.21" "pytest>=7" "matplotlib>=3.5"
  (cd python && VIRTUAL_ENV="$venv" PATH="$venv/bin:$PATH" maturin develop --quiet)
  echo "the vkshade module is in $venv: $venv/bin/python -c 'import vkshade'" >&2
}

[ $# -gt 0 ] && shift
case "$cmd" in
  render) exec cargo run --release --quiet --bin render -- "$@" ;;
  test)
    python_module
    # With options, exactly `cargo test` with them. Without, the same targets in two lanes at
    # once: on 2 cores one lane alone left a core idle for about a third of the run (shader
    # compilation, a process starting, Slurm scheduling), and the lanes keep the suite under
    # 10 minutes. Lane 1 is the documentation test and the fuzzers; lane 2 everything else.
    [ $# -gt 0 ] && exec cargo test "$@"
    cargo test --no-run --quiet
    lane1=(doc_commands fuzz_obj fuzz_scene fuzz_gltf shipped_scenes)
    lane2=()
    for t in tests/*.rs; do
      t=$(basename "$t" .rs)
      [[ " ${lane1[*]} " == *" $t "* ]] || lane2+=("$t")
    done
    logs="${CARGO_TARGET_DIR:-$root/target}/test-lanes"
    mkdir -p "$logs"
    # --no-fail-fast: a failure in one target does not hide the others' results.
    cargo test -p vkshade --no-fail-fast $(printf -- '--test %s ' "${lane1[@]}") \
      >"$logs/lane-1.log" 2>&1 &
    first=$!
    for t in bench/tests/*.rs; do lane2+=("$(basename "$t" .rs)"); done
    # Both packages in one run, as `cargo test` builds them (the harness alone would build
    # the library again with its own features).
    cargo test -p vkshade -p vkshade-bench --no-fail-fast --lib --bins $(printf -- '--test %s ' "${lane2[@]}") \
      >"$logs/lane-2.log" 2>&1 &
    second=$!
    status=0
    wait "$first" || status=1
    cat "$logs/lane-1.log"
    wait "$second" || status=1
    cat "$logs/lane-2.log"
    [ "$status" -eq 0 ] && echo "all tests passed (two lanes; logs in $logs)" >&2 ||
      echo "error: a test failed: see the output above (logs in $logs)" >&2
    exit "$status"
    ;;
  python) python_module ;;
  bench) exec cargo run --release --quiet --bin bench -- "$@" ;;
  gallery)
    cargo build --release --quiet --bin render
    render="${CARGO_TARGET_DIR:-target}/release/render" # where cargo put it
    mkdir -p assets/gallery/images
    for scene in assets/gallery/*.toml; do
      name=$(basename "$scene" .toml)
      # A scene may ask for render options in a "# render: ..." line (e.g. --mode all).
      read -r -a extra <<<"$(sed -n 's/^# render: //p' "$scene")"
      "$render" "$scene" -o "assets/gallery/images/$name.png" ${extra[@]+"${extra[@]}"} >/dev/null
      echo "$scene -> assets/gallery/images/$name*.png"
    done
    ;;
  setup) ;;
  *) echo "usage: $0 render [options] | test [cargo test options] | bench [options] | gallery | python | setup" >&2; exit 2 ;;
esac
