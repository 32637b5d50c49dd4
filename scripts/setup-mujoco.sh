#!/usr/bin/env bash
# Installs MuJoCo 3.17.0 (the version mujoco-rs 7.0.0 binds) into
# third_party/mujoco, from PyPI only:
#   lib/      libmujoco.so.3.17.0 from the `mujoco` wheel, and the libmujoco.so link mujoco-rs needs
#   include/  its headers;  LICENSE*  its licence files
#   models/   ant.xml and half_cheetah.xml from the gymnasium wheel (MIT), with that licence
#   python/   the `mujoco` Python bindings of the same version, for the parity test
# Idempotent: a complete install is left as it is. .cargo/config.toml points
# MUJOCO_DYNAMIC_LINK_DIR at lib/; the trainer's build script adds an rpath.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
version=3.17.0
gymnasium=1.2.2
dest="$root/third_party/mujoco"
stamp="$dest/.installed-$version"
[ -f "$stamp" ] && exit 0

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
pip() { python3 -m pip --disable-pip-version-check -q "$@"; }
pip download --no-deps --only-binary=:all: --platform manylinux_2_28_x86_64 \
  --python-version 3.11 --implementation cp "mujoco==$version" -d "$work"
pip download --no-deps --only-binary=:all: "gymnasium==$gymnasium" -d "$work"

rm -rf "$dest"
mkdir -p "$dest/lib" "$dest/include" "$dest/models"
python3 - "$work" "$dest" "$version" "$gymnasium" <<'PY'
import glob, shutil, sys, zipfile
work, dest, version, gym = sys.argv[1:]
with zipfile.ZipFile(glob.glob(f"{work}/mujoco-{version}-*.whl")[0]) as z:
    for name in z.namelist():
        if name == f"mujoco/libmujoco.so.{version}":
            target = f"{dest}/lib/libmujoco.so.{version}"
        elif name.startswith("mujoco/include/") and not name.endswith("/"):
            target = f"{dest}/include/" + name[len("mujoco/include/"):]
        elif "/licenses/" in name and not name.endswith("/"):
            target = f"{dest}/" + name.rsplit("/", 1)[1]
        else:
            continue
        import os
        os.makedirs(os.path.dirname(target), exist_ok=True)
        with z.open(name) as src, open(target, "wb") as out:
            shutil.copyfileobj(src, out)
with zipfile.ZipFile(glob.glob(f"{work}/gymnasium-{gym}-*.whl")[0]) as z:
    for name, target in [
        ("gymnasium/envs/mujoco/assets/ant.xml", "ant.xml"),
        ("gymnasium/envs/mujoco/assets/half_cheetah.xml", "half_cheetah.xml"),
        (f"gymnasium-{gym}.dist-info/licenses/LICENSE", "LICENSE.gymnasium"),
    ]:
        with z.open(name) as src, open(f"{dest}/models/{target}", "wb") as out:
            shutil.copyfileobj(src, out)
PY
ln -sf "libmujoco.so.$version" "$dest/lib/libmujoco.so"
pip install --root-user-action=ignore --no-compile --target "$dest/python" "$work"/mujoco-$version-*.whl
touch "$stamp"
echo "setup-mujoco: MuJoCo $version in $dest"
