#!/usr/bin/env bash
# The test command of pta_walker (CI runs it through .ci/run). Idempotent and self-contained on a
# fresh Debian machine with Rust and Python 3.11:
#   1. system tools   cmake from apt-get if missing (as root, or through sudo)
#   2. venv           .venv at the repo root from tests/requirements.txt (recreated when that file
#                     or the Python interpreter changes; stamp .venv/.pta_requirements.stamp)
#   3. msgs           builds and installs msg/ (pta_walker_msgs) into the venv prefix, build dir
#                     target/msg_build (rebuilt when msg/ or the venv changes; stamp
#                     .venv/.pta_msgs.stamp); likewise tests/interfaces/{tf2_msgs,nav_msgs,
#                     visualization_msgs} (the standard messages without a wheel; build dirs
#                     target/interfaces_build/<pkg>, stamps .venv/.pta_iface_<pkg>.stamp)
#   4. cargo build    cargo build --release --workspace --all-targets
#   5. cargo test     cargo test --release --workspace (every crate; reuses the build of stage 4)
#   5b. fuzz          fuzz/run --all --seconds N: builds the libFuzzer targets of fuzz/ (their own
#                     workspace, target/fuzz) and runs each for N s (PTA_FUZZ_SECONDS, default 4);
#                     any crash or panic fails the stage
#   6. pytest         the rclpy integration tests (tests/python) and the simulator (tests/sim)
# Any failure stops the run with a non-zero exit. pytest must run at least one test, and a
# skipped (or xfailed) test counts as a failure.
#
# Knobs (environment):
#   PTA_PYTEST_PATHS   space-separated pytest paths, default "tests/python tests/sim".
#   PTA_PYTEST_ARGS    extra pytest arguments, e.g. "-k msgs -x".
#   PTA_PYTHON         the Python 3.11 interpreter to build the venv from (default python3.11 or
#                      python3).
set -euo pipefail

DEFAULT_PYTEST_PATHS="tests/python tests/sim"

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
VENV="$ROOT/.venv"
REQUIREMENTS="$ROOT/tests/requirements.txt"
MSG_SRC="$ROOT/msg"
MSG_BUILD="$ROOT/target/msg_build"
REPORT_DIR="$ROOT/target/test-reports"
# Bump these when the recipe below changes in a way the stamps cannot see.
VENV_RECIPE=1
MSG_RECIPE=1

# ---------------------------------------------------------------------------------------------
# stage bookkeeping: timing per stage, a clear message on failure
STAGE_NAMES=()
STAGE_TIMES=()
CURRENT_STAGE="(setup)"
RUN_START=$EPOCHREALTIME

elapsed_since() { awk -v a="$1" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.1f", b - a }'; }

print_timings() {
  local i
  echo "---- stage timings ----"
  for i in "${!STAGE_NAMES[@]}"; do
    printf '  %-14s %7s s\n' "${STAGE_NAMES[$i]}" "${STAGE_TIMES[$i]}"
  done
  printf '  %-14s %7s s\n' "total" "$(elapsed_since "$RUN_START")"
}

on_exit() {
  local rc=$?
  if [[ $rc -ne 0 ]]; then
    echo
    echo "!!!! run_all.sh FAILED (exit $rc) in stage: $CURRENT_STAGE" >&2
  fi
  print_timings
  exit "$rc"
}
trap on_exit EXIT

stage() {  # stage NAME FUNCTION
  local name=$1 fn=$2 t0=$EPOCHREALTIME
  CURRENT_STAGE=$name
  echo
  echo "==== [$name] ===="
  "$fn"
  STAGE_NAMES+=("$name")
  STAGE_TIMES+=("$(elapsed_since "$t0")")
  echo "==== [$name] done in ${STAGE_TIMES[-1]} s"
  CURRENT_STAGE="(between stages)"
}

die() { echo "ERROR: $*" >&2; exit 1; }

sha256_of_stdin() { sha256sum | cut -d' ' -f1; }

as_root() {
  if [[ $(id -u) -eq 0 ]]; then "$@"
  elif command -v sudo >/dev/null 2>&1; then sudo "$@"
  else die "need root or sudo to run: $*"
  fi
}

# ---------------------------------------------------------------------------------------------
stage_system() {
  command -v cargo >/dev/null 2>&1 || die "cargo not found (the Rust toolchain must be installed)"
  command -v c++ >/dev/null 2>&1 || command -v g++ >/dev/null 2>&1 \
    || die "no C++ compiler found (needed to build msg/)"
  if ! command -v cmake >/dev/null 2>&1; then
    echo "cmake missing: installing it with apt-get"
    as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends cmake
  fi
  echo "cmake: $(cmake --version | head -n1)"
  echo "cargo: $(cargo --version)"

  if [[ -n "${PTA_PYTHON:-}" ]]; then PYTHON=$PTA_PYTHON
  elif command -v python3.11 >/dev/null 2>&1; then PYTHON=python3.11
  else PYTHON=python3
  fi
  local ver
  ver="$("$PYTHON" -c 'import sys; print("%d.%d" % sys.version_info[:2])')" \
    || die "cannot run Python interpreter '$PYTHON'"
  # The ROS 2 wheels pinned in tests/requirements.txt are built for CPython 3.11.
  [[ $ver == 3.11 ]] || die "'$PYTHON' is Python $ver; the ROS 2 wheels need Python 3.11 (set PTA_PYTHON)"
  # the real interpreter, not a pyenv shim, so that the venv stamp names what built the venv
  PYTHON="$("$PYTHON" -c 'import sys; print(sys.executable)')"
  echo "python: $PYTHON ($("$PYTHON" -c 'import platform; print(platform.python_version())'))"
  # Building msg/ compiles Python extension modules: Python.h must be there (Debian's own
  # python3 has it only with python3-dev; a pyenv or python.org build ships it).
  if ! "$PYTHON" -c 'import os, sysconfig, sys; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))'; then
    echo "Python.h missing for $PYTHON: installing python3-dev with apt-get"
    as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends python3-dev
  fi
}

stage_venv() {
  local stamp_file="$VENV/.pta_requirements.stamp" want have=""
  want="$( { echo "recipe $VENV_RECIPE"; "$PYTHON" -c 'import sys; print(sys.version)';
             echo "$PYTHON"; cat "$REQUIREMENTS"; } | sha256_of_stdin)"
  [[ -f $stamp_file ]] && have="$(cat "$stamp_file")"
  if [[ -x $VENV/bin/python && $have == "$want" ]]; then
    echo "venv up to date ($VENV)"
    return
  fi
  echo "creating $VENV from tests/requirements.txt"
  rm -rf "$VENV"
  if ! "$PYTHON" -m venv "$VENV"; then
    # Debian's system Python needs python3-venv for ensurepip.
    rm -rf "$VENV"
    as_root env DEBIAN_FRONTEND=noninteractive apt-get update -qq
    as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv
    "$PYTHON" -m venv "$VENV"
  fi
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-input -r "$REQUIREMENTS"
  "$VENV/bin/python" -m pip check
  echo "$want" > "$stamp_file"
}

# Paths the ROS wheels' shared libraries live in (what ros_wheels_bootstrapper puts on
# LD_LIBRARY_PATH when a venv Python starts); the cmake generators need them during the build.
wheel_lib_path() {
  local site p out="$VENV/lib"
  site="$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["platlib"])')"
  for p in "$site"/ros_*.libs; do [[ -d $p ]] && out="$out:$p"; done
  echo "$out"
}

# import_ok PY: runs the Python statement with the venv's Python and no ROS variables set
# (installing into the venv prefix means none are needed).
import_ok() {
  (cd /tmp && env -u LD_LIBRARY_PATH -u AMENT_PREFIX_PATH -u _ROS_WHEELS_BOOTSTRAP_COMPLETE \
    "$VENV/bin/python" -c "$1") >/dev/null 2>&1
}

# build_interface_package NAME SRC BUILD STAMP CHECK [EXTRA_FILE...]: builds the ROS 2 interface
# package at SRC with plain cmake in BUILD and installs it into the venv prefix, unless STAMP
# (hash of every file of SRC and the EXTRA_FILEs, the venv stamp, cmake's version) matches and
# the Python statement CHECK works.
build_interface_package() {
  local name=$1 src=$2 build=$3 stamp_file=$4 check=$5 want have=""
  shift 5
  want="$( { echo "recipe $MSG_RECIPE"; cat "$VENV/.pta_requirements.stamp"; cmake --version | head -n1;
             (cd "$src" && find . -type f -print0 | LC_ALL=C sort -z | xargs -0 sha256sum);
             for f in "$@"; do sha256sum "$f"; done; } | sha256_of_stdin)"
  [[ -f $stamp_file ]] && have="$(cat "$stamp_file")"
  if [[ $have == "$want" ]] && import_ok "$check"; then
    echo "$name up to date (installed in $VENV)"
    return
  fi
  echo "building $name from ${src#"$ROOT"/} into $VENV (build dir ${build#"$ROOT"/})"
  rm -rf "$build" "$stamp_file"
  mkdir -p "$build"
  local ldp log="$build/build.log"
  ldp="$(wheel_lib_path)${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  if ! (
      export AMENT_PREFIX_PATH="$VENV" _ROS_WHEELS_BOOTSTRAP_COMPLETE=1 LD_LIBRARY_PATH="$ldp"
      set -x
      cmake -S "$src" -B "$build" \
        -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_PREFIX_PATH="$VENV" \
        -DCMAKE_INSTALL_PREFIX="$VENV" \
        -DPython3_EXECUTABLE="$VENV/bin/python3" \
        -DBUILD_TESTING=OFF
      cmake --build "$build" -j "$(nproc)"
      cmake --install "$build"
    ) >"$log" 2>&1; then
    tail -n 150 "$log" >&2
    die "building $name failed (full log: $log)"
  fi
  grep -E "^-- $name:" "$log" || true
  import_ok "$check" || die "$name was built but '$check' fails in the venv"
  echo "$want" > "$stamp_file"
  echo "installed $name (log: $log)"
}

# The standard interface packages the node publishes that have no Python wheel here: the subset
# of each that the node uses, from tests/interfaces/<pkg>/msg (see tests/README.md).
EXTRA_INTERFACES=(tf2_msgs nav_msgs visualization_msgs)
declare -A EXTRA_INTERFACE_CHECK=(
  [tf2_msgs]="from tf2_msgs.msg import TFMessage; from rclpy.serialization import serialize_message; serialize_message(TFMessage())"
  [nav_msgs]="from nav_msgs.msg import Odometry; from rclpy.serialization import serialize_message; serialize_message(Odometry())"
  [visualization_msgs]="from visualization_msgs.msg import MarkerArray, Marker; from rclpy.serialization import serialize_message; serialize_message(MarkerArray(markers=[Marker()]))"
)

stage_msgs() {
  build_interface_package pta_walker_msgs "$MSG_SRC" "$MSG_BUILD" "$VENV/.pta_msgs.stamp" \
    'from pta_walker_msgs.msg import FootPressure, WalkState; from rclpy.serialization import serialize_message; serialize_message(FootPressure()); serialize_message(WalkState())'
  local pkg
  for pkg in "${EXTRA_INTERFACES[@]}"; do
    build_interface_package "$pkg" "$ROOT/tests/interfaces/$pkg" "$ROOT/target/interfaces_build/$pkg" \
      "$VENV/.pta_iface_$pkg.stamp" "${EXTRA_INTERFACE_CHECK[$pkg]}" \
      "$ROOT/tests/interfaces/fix_wheel_py_includes.cmake"
  done
}

CARGO_LOCKED=()
stage_cargo_build() {
  if [[ -f Cargo.lock ]]; then CARGO_LOCKED=(--locked); fi
  cargo build --release --workspace --all-targets "${CARGO_LOCKED[@]}"
}

RUST_PASSED=0 RUST_FAILED=0 RUST_IGNORED=0
stage_cargo_test() {
  # --release: the Python tests need the release binary anyway, so this reuses stage 4's build
  # instead of compiling the whole dependency tree a second time in the dev profile (minutes on 2
  # cores); property tests also run faster optimised.
  mkdir -p "$REPORT_DIR"
  local log="$REPORT_DIR/cargo-test.log"
  cargo test --release --workspace "${CARGO_LOCKED[@]}" 2>&1 | tee "$log"
  read -r RUST_PASSED RUST_FAILED RUST_IGNORED < <(awk '
    /^test result:/ { for (i = 1; i <= NF; i++) {
        if ($(i+1) ~ /^passed/) p += $i; if ($(i+1) ~ /^failed/) f += $i; if ($(i+1) ~ /^ignored/) g += $i } }
    END { print p + 0, f + 0, g + 0 }' "$log")
  echo "rust tests: $RUST_PASSED passed, $RUST_FAILED failed, $RUST_IGNORED ignored"
  [[ $RUST_FAILED -eq 0 ]] || die "cargo test reported failures"
}

stage_fuzz() {
  # A smoke run: the fuzzer's build (a second build of the whole tree, instrumented) costs more
  # than its seconds of fuzzing, so it is built without debug info and at opt-level 1 here
  # (PTA_FUZZ_FULL_BUILD=1: the benchmark's profile). The benchmark command is fuzz/run itself.
  if [[ ${PTA_FUZZ_FULL_BUILD:-0} == 1 ]]; then
    "$ROOT/fuzz/run" --all --seconds "${PTA_FUZZ_SECONDS:-4}"
  else
    CARGO_PROFILE_RELEASE_DEBUG=0 CARGO_PROFILE_RELEASE_OPT_LEVEL=1 \
      "$ROOT/fuzz/run" --all --seconds "${PTA_FUZZ_SECONDS:-4}"
  fi
}

PY_PASSED=0
stage_pytest() {
  local paths=() p
  read -r -a paths <<< "${PTA_PYTEST_PATHS:-$DEFAULT_PYTEST_PATHS}"
  for p in "${paths[@]}"; do [[ -e $p ]] || die "pytest path '$p' does not exist"; done
  local extra=()
  [[ -n "${PTA_PYTEST_ARGS:-}" ]] && read -r -a extra <<< "$PTA_PYTEST_ARGS"

  mkdir -p "$REPORT_DIR"
  local junit="$REPORT_DIR/pytest.xml"
  rm -f "$junit"
  # A hermetic ROS environment: loopback-only discovery, the one RMW we ship, no stray Fast DDS
  # profiles or peers from the caller's shell. ROS_DOMAIN_ID is chosen per test by conftest.py.
  # ros_wheels_bootstrapper sets LD_LIBRARY_PATH itself when the venv Python starts: unset its
  # guard so that a caller's value (from another venv) cannot leave it unset.
  local rc=0
  env -u _ROS_WHEELS_BOOTSTRAP_COMPLETE -u ROS_STATIC_PEERS -u ROS_LOCALHOST_ONLY \
      -u ROS_DISCOVERY_SERVER -u FASTDDS_DEFAULT_PROFILES_FILE -u FASTRTPS_DEFAULT_PROFILES_FILE \
      -u FASTDDS_BUILTIN_TRANSPORTS -u ROS_DOMAIN_ID \
      ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST RMW_IMPLEMENTATION=rmw_fastrtps_cpp \
      ROS_LOG_DIR="$ROOT/target/ros_log" \
      PTA_WALKER_BIN="${CARGO_TARGET_DIR:-$ROOT/target}/release/pta_walker" \
      "$VENV/bin/python" -m pytest "${paths[@]}" \
        --basetemp="$ROOT/target/pytest_tmp" \
        --junitxml="$junit" -o junit_family=xunit2 \
        "${extra[@]}" || rc=$?
  case $rc in
    0) ;;
    5) die "pytest collected no tests" ;;
    *) die "pytest failed (exit $rc)" ;;
  esac
  # Independent of conftest hooks: the JUnit report must show >0 tests, none skipped or failed.
  PY_PASSED="$("$VENV/bin/python" "$ROOT/tests/check_junit.py" "$junit")"
}

stage system       stage_system
stage venv         stage_venv
stage msgs         stage_msgs
stage "cargo build" stage_cargo_build
stage "cargo test" stage_cargo_test
stage fuzz         stage_fuzz
stage pytest       stage_pytest
CURRENT_STAGE="(done)"
print_timings
trap - EXIT
echo "rust: $RUST_PASSED passed, $RUST_IGNORED ignored; python: $PY_PASSED passed"
echo "total: $((RUST_PASSED + PY_PASSED)) passed, 0 failed"
