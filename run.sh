#!/usr/bin/env bash
# vogen's two entry points on a fresh Debian machine (root, Python 3.11, no GPU):
#   bash run.sh demo [vogen render options]   set up, render the demo sequence into demo/, write its preview
#   bash run.sh test [pytest options]         set up (with test needs) and run the test suite
#   bash run.sh lock                          refresh requirements.lock from the newest versions the
#                                             ranges in pyproject.toml allow (then re-run the tests and
#                                             `vogen bench regress`, and commit the lock with any re-freeze)
# Both are idempotent: set-up steps that are already done are skipped.
set -euo pipefail
cd "$(dirname "$0")"
VENV=.venv
PY="$VENV/bin/python"
# Exact versions the suite is tested with: every install goes through this constraints file, so a new
# release of mujoco or numpy cannot move the frozen regression cases. pyproject.toml keeps its ranges
# for library users. PyOpenGL is not in it (see below: it is installed over pyrender's pin).
LOCK=requirements.lock

log() { printf '[run.sh] %s\n' "$*" >&2; }

ensure_system() {
  # OSMesa: pyrender's headless CPU rasteriser.
  if ! ldconfig -p 2>/dev/null | grep -q 'libOSMesa\.so'; then
    log "installing libosmesa6 (apt)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq libosmesa6 >/dev/null
  fi
}

check_imports() {
  PYOPENGL_PLATFORM=osmesa "$PY" -c "import pyrender, mujoco, cv2, colour, torch; from OpenGL import osmesa; osmesa.OSMesaCreateContextAttribs"
}

ensure_python() {
  local extras="$1" stamp want
  [ -x "$PY" ] || { log "creating $VENV"; python3 -m venv "$VENV"; }
  stamp="$VENV/.vogen-setup-$extras"
  want=$(cat pyproject.toml run.sh "$LOCK" | sha256sum | cut -d' ' -f1)
  if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && check_imports 2>/dev/null; then
    return 0
  fi
  log "installing Python packages into $VENV (extras: $extras)"
  install_packages "$extras" -c "$LOCK"
  check_imports || { log "set-up finished but imports fail; see the messages above"; exit 1; }
  echo "$want" > "$stamp"
}

# install_packages EXTRAS [pip options]: the project and its pinned companions into $PY's venv.
install_packages() {
  local extras="$1"; shift
  "$PY" -m pip install -q "$@" --upgrade pip
  # torch first, pinned: pip takes the CPU build from this machine's disk; an unpinned torch would
  # pull a multi-GB CUDA build.
  "$PY" -m pip install -q "$@" torch==2.13.0
  if [ "$extras" = "test" ]; then
    "$PY" -m pip install -q "$@" -e ".[test]"
  else
    "$PY" -m pip install -q "$@" -e .
  fi
  # pyrender 0.1.45 pins PyOpenGL 3.1.0, whose OSMesa binding lacks OSMesaCreateContextAttribs.
  # 3.1.10 works; pip warns about the pin, which is expected.
  "$PY" -m pip install -q PyOpenGL==3.1.10 2>&1 | grep -v -e "dependency conflicts" -e "requires PyOpenGL==3.1.0" -e "^WARNING: Location" >&2 || true
}

refresh_lock() {
  # A throw-away venv with the newest versions the ranges allow (no lock), frozen into $LOCK.
  local venv=.venv-lock
  rm -rf "$venv"
  log "creating $venv with the newest allowed versions"
  python3 -m venv "$venv"
  PY="$venv/bin/python" install_packages test
  {
    echo "# Exact versions the test suite passes with; run.sh installs with pip -c $LOCK."
    echo "# Refresh: bash run.sh lock (then bash run.sh test and vogen bench regress; re-freeze if needed)."
    echo "# PyOpenGL is installed separately (3.1.10 over pyrender's 3.1.0 pin), so it is not listed."
    "$venv/bin/python" -m pip freeze --all --exclude-editable | grep -v -i -e '^pyopengl==' | sed 's/+cpu$//'
  } > "$LOCK.tmp"
  mv "$LOCK.tmp" "$LOCK"
  rm -rf "$venv"
  log "wrote $LOCK ($(grep -vc '^#' "$LOCK") packages)"
}

cmd="${1:-}"
shift || true
case "$cmd" in
  demo)
    ensure_system
    ensure_python base
    # demo/ belongs to this command: it is re-rendered on each run.
    exec "$VENV/bin/vogen" render --preset town --seed 0 --frames 100 --out demo --overwrite "$@"
    ;;
  test)
    ensure_system
    ensure_python test
    exec "$PY" -m pytest -q "$@"
    ;;
  lock)
    refresh_lock
    ;;
  *)
    echo "usage: bash run.sh demo [vogen render options] | bash run.sh test [pytest options] | bash run.sh lock" >&2
    exit 2
    ;;
esac
