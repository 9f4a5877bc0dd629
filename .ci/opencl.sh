#!/usr/bin/env bash
# Install an OpenCL driver (PoCL, Debian's ocl-icd-libopencl1 + pocl-opencl-icd) where this
# machine lets us: root and apt-get present. Exits 0 when libOpenCL.so.1 and a driver are there
# (already or after the install); otherwise prints one line saying why the OpenCL tests are
# skipped, and exits 1.
set -uo pipefail
have_driver() {
  ldconfig -p 2>/dev/null | grep -q 'libOpenCL\.so\.1' && ls /etc/OpenCL/vendors/*.icd >/dev/null 2>&1
}
if have_driver; then
  exit 0
fi
if [[ $(id -u) != 0 ]] || ! command -v apt-get >/dev/null; then
  echo "OpenCL tests skipped: no OpenCL driver, and PoCL cannot be installed here (needs root and apt-get)"
  exit 1
fi
if ! { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
    ocl-icd-libopencl1 pocl-opencl-icd; } >/tmp/opencl-install.log 2>&1; then
  echo "OpenCL tests skipped: apt-get could not install PoCL (log: /tmp/opencl-install.log)"
  exit 1
fi
if ! have_driver; then
  echo "OpenCL tests skipped: PoCL installed but no OpenCL driver is registered"
  exit 1
fi
echo "OpenCL: PoCL installed (OpenMM's OpenCL platform runs the kernel route on the CPU)"
