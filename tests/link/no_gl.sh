#!/usr/bin/env bash
# Fails if a binary loads GL: the server's and the fuzzers' binaries reach rendering through
# renderer/Renderer.h alone, and GL joins the program only in app/ (docs/architecture.md).
#   tests/link/no_gl.sh --gl GL_BINARY BINARY...
# GL_BINARY (build/trompe) must load libEGL and libOpenGL, so that an ldd that finds nothing is
# not mistaken for a clean link; every other BINARY must load neither (nor libGL, libGLX, libgbm).
set -euo pipefail
[ "${1:-}" = --gl ] && [ $# -ge 3 ] || { echo "usage: $0 --gl GL_BINARY BINARY..." >&2; exit 2; }
gl_binary="$2"
shift 2
gl_libraries='lib(EGL|OpenGL|GL|GLX|gbm)\.so'
# ldd's whole answer first: `ldd | grep -q` under pipefail fails when grep stops reading early.
gl_loads=$(ldd "$gl_binary")
for library in libEGL libOpenGL; do
  grep -q "$library\.so" <<< "$gl_loads" || { echo "no_gl: $gl_binary does not load $library: ldd is not telling"; exit 1; }
done
status=0
for binary in "$@"; do
  [ -x "$binary" ] || { echo "no_gl: $binary is not built"; status=1; continue; }
  loads=$(ldd "$binary")
  if found=$(grep -E "$gl_libraries" <<< "$loads"); then
    echo "no_gl: $binary loads GL:"
    echo "$found"
    status=1
  else
    echo "no_gl: $binary loads no GL"
  fi
done
exit "$status"
