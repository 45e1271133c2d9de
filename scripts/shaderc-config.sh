#!/usr/bin/env bash
# Writes .cargo/config.toml so shaderc-sys links Debian/Ubuntu's static shaderc + glslang libraries.
# Why: Debian's shared libshaderc.so.1 (libshaderc-dev 2023.2) leaves ~190 glslang/SPIRV-Tools
# symbols undefined, so shaderc-sys's normal link fails, and building shaderc from source takes
# ~10 minutes. The override is written only where those static libraries exist, so a machine whose
# system shaderc links normally is left alone.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
multiarch=$(gcc -print-multiarch 2>/dev/null || true)
libdir="/usr/lib/${multiarch}"
triple=$(rustc -vV | sed -n 's/^host: //p')
conf="$root/.cargo/config.toml"
if [ -n "$multiarch" ] && [ -f "$libdir/libshaderc_combined.a" ] && [ -f "$libdir/libglslang.a" ]; then
  mkdir -p "$root/.cargo"
  cat >"$conf" <<TOML
# Written by scripts/shaderc-config.sh (see there for why). Safe to delete.
[target.${triple}.shaderc]
rustc-link-search = ["native=${libdir}"]
rustc-link-lib = ["static=shaderc_combined", "static=glslang", "static=MachineIndependent",
  "static=GenericCodeGen", "static=OSDependent", "static=OGLCompiler", "static=SPIRV",
  "static=SPIRV-Tools-opt", "static=SPIRV-Tools", "dylib=stdc++"]
TOML
fi
