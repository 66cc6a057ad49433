#!/usr/bin/env bash
# Installs, through apt-get, the system libraries glsl_fixedfunc needs where they
# are missing: Mesa's EGL and llvmpipe (the renderer and the legacy-GL oracle),
# libOSMesa (the fallback backend), libGL/libOpenGL (PyOpenGL), python3-venv,
# headless Chromium (the tests open the HTML reports in it), and for the port's
# tests apitrace with its tracers, gcc and the GLU/EGL headers (they compile the
# legacy C programs of tests/legacy_programs and trace them).
set -euo pipefail

need=()
LDCONFIG=$(command -v ldconfig || echo /sbin/ldconfig)
have_lib() { "$LDCONFIG" -p 2>/dev/null | grep -q "$1"; }
have_lib 'libEGL.so.1'          || need+=(libegl1)
have_lib 'libEGL_mesa.so.0'     || need+=(libegl-mesa0)
ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1 || need+=(libgl1-mesa-dri)
have_lib 'libOSMesa.so'         || need+=(libosmesa6)
have_lib 'libGL.so.1'           || need+=(libgl1)
have_lib 'libOpenGL.so.0'       || need+=(libopengl0)
python3 -c 'import venv, ensurepip' >/dev/null 2>&1 || need+=(python3-venv)
command -v chromium-headless-shell >/dev/null 2>&1 \
  || [ -x /usr/lib/chromium/chromium-headless-shell ] \
  || need+=(chromium-headless-shell)
command -v apitrace >/dev/null 2>&1 || need+=(apitrace)
ls /usr/lib/*/apitrace/wrappers/egltrace.so >/dev/null 2>&1 || need+=(apitrace-tracers)
command -v gcc >/dev/null 2>&1     || need+=(gcc)
[ -f /usr/include/GL/glu.h ]       || need+=(libglu1-mesa-dev)
[ -f /usr/include/EGL/egl.h ]      || need+=(libegl-dev)

if [ ${#need[@]} -eq 0 ]; then
  exit 0
fi
echo "installing system packages: ${need[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${need[@]}"
