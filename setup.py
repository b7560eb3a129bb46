"""Build script of biobiped: the Python package and its C extension biobiped._core.

The extension compiles the library sources in csrc/{core,sim,opt}/ together with the binding sources in
csrc/pyext/, so the Python package needs no installed libbiobiped. NLopt, used by the design
optimization, is found with pkg-config when the library has it.
"""
import glob
import shutil
import subprocess
import sysconfig

import numpy
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext


def pkg_config(*args):
    if shutil.which("pkg-config") is None:
        return None
    try:
        out = subprocess.run(["pkg-config", *args], check=True, capture_output=True, text=True)
    except subprocess.CalledProcessError:
        return None
    return out.stdout.split()


lib_sources = sorted(glob.glob("csrc/core/*.c") + glob.glob("csrc/sim/*.c") + glob.glob("csrc/opt/*.c")
                     + glob.glob("csrc/model/*.c"))
# Vendored third-party code (third_party/README.md), compiled with its own flags as in the
# Makefile (CJSON_FLAGS): not held to our warnings, its symbols hidden.
cjson_sources = ["third_party/cjson/cJSON.c"]
CJSON_FLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-fvisibility=hidden"]
ext_sources = sorted(glob.glob("csrc/pyext/*.c"))
headers = sorted(glob.glob("include/biobiped/*.h") + glob.glob("csrc/*/*.h")
                 + ["third_party/cjson/cJSON.h"])

# The Makefile's WARN.
WARN = ["-Wall", "-Wextra", "-Wshadow", "-Wconversion", "-Wstrict-prototypes",
        "-Wmissing-prototypes", "-pedantic"]
macros = [("NPY_NO_DEPRECATED_API", "NPY_1_7_API_VERSION")]
# NLopt as the Makefile finds it: pkg-config when it knows the library, else plain -lnlopt.
nlopt_l = pkg_config("--libs-only-l", "nlopt") or ["-lnlopt"]
libraries = [f[2:] for f in nlopt_l if f != "-lm"] + ["m"]
library_dirs = [f[2:] for f in pkg_config("--libs-only-L", "nlopt") or []]
nlopt_include = [f[2:] for f in pkg_config("--cflags-only-I", "nlopt") or []]

ext = Extension(
    "biobiped._core",
    sources=lib_sources + ext_sources,
    include_dirs=["include", "csrc", "third_party", numpy.get_include()] + nlopt_include,
    define_macros=macros,
    libraries=libraries,
    library_dirs=library_dirs,
    # Same flags as the Makefile: no errno from sqrt and no FP traps let the kernels
    # vectorise; no FMA contraction keeps the CPU-specific clones bit-identical. Python's own
    # CFLAGS carry -fwrapv, which blocks vectorising the grid loops (1.6x slower): undo it.
    # The Makefile's warnings, as errors: Python's and numpy's headers are system headers here
    # (-isystem), so only our own code is held to them.
    # -fno-semantic-interposition: calls within the extension bind to its own functions, which
    # GCC may then inline as in the Makefile's static library (1.6 % fewer instructions).
    extra_compile_args=["-O3", "-fno-wrapv", "-fno-math-errno", "-fno-trapping-math",
                        "-ffp-contract=off", "-fno-semantic-interposition", "-pthread", *WARN,
                        "-Werror",
                        "-isystem", sysconfig.get_paths()["include"],
                        "-isystem", numpy.get_include()],
    # POSIX threads for the batch runner (csrc/sim/bb_sim_batch.c), as in the Makefile.
    extra_link_args=["-pthread"],
    depends=headers,
)



class BuildExt(build_ext):
    """build_ext that first compiles the vendored sources with their own flags and links their
    objects into the extension (one Extension has one set of flags, and ours are -Werror)."""

    def build_extension(self, ext):
        objects = self.compiler.compile(cjson_sources, output_dir=self.build_temp,
                                        extra_postargs=CJSON_FLAGS, depends=cjson_sources)
        ext.extra_objects = [o for o in (ext.extra_objects or []) if o not in objects] + objects
        super().build_extension(ext)


setup(ext_modules=[ext], cmdclass={"build_ext": BuildExt})
