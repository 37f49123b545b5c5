"""pip install --no-build-isolation ./python: the gearpi package against the gearpi library
installed by `cmake --install` (found by pkg-config: PKG_CONFIG_PATH=PREFIX/lib/pkgconfig
for a prefix of one's own), with Debian's python3-setuptools and python3-numpy and no
network. The CMake build (python/CMakeLists.txt) is the other way; docs/PYTHON.md."""
import glob
import os
import subprocess

import numpy
from setuptools import Extension, setup

here = os.path.dirname(os.path.abspath(__file__))


def pkg_config(*args):
    try:
        out = subprocess.run(["pkg-config", *args, "gearpi"], check=True, text=True,
                             capture_output=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        raise SystemExit("gearpi: pkg-config does not find the gearpi library (install it "
                         "with cmake --install, and set PKG_CONFIG_PATH=PREFIX/lib/pkgconfig "
                         f"for a prefix of your own): {e}")
    return out.split()


version = pkg_config("--modversion")[0]
flags = pkg_config("--cflags", "--libs")
libdir = pkg_config("--variable=libdir")[0]
ext = Extension(
    "gearpi._gearpi",
    sources=sorted(glob.glob(os.path.join("src", "*.c"))),
    include_dirs=[numpy.get_include()] + [f[2:] for f in flags if f.startswith("-I")],
    library_dirs=[f[2:] for f in flags if f.startswith("-L")],
    libraries=[f[2:] for f in flags if f.startswith("-l")],
    runtime_library_dirs=[libdir],
    define_macros=[("GP_VERSION", f'"{version}"')],
    extra_compile_args=["-std=c11", "-fvisibility=hidden"],
)
setup(name="gearpi", version=version,
      description="Random response of a spur gear pair: path integration, Monte Carlo, "
                  "deterministic response (the Python interface of libgearpi)",
      packages=["gearpi"], ext_modules=[ext], python_requires=">=3.10",
      install_requires=["numpy"], extras_require={"plot": ["matplotlib"], "progress": ["tqdm"]})
