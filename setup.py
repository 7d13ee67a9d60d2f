"""Build of the optional C extension ``tripod.model._ctripod`` (the compiled plant).

Everything else is declared in ``pyproject.toml``. The extension is plain C (the generated
``tripod/model/_csrc/tripod_gen.c``, compiled a second time with AVX2 and FMA by
``tripod_gen_avx2.c`` where GCC 11+ targets x86-64, and the hand-written ``plant.c``; Python's
C API only: no
Pinocchio, Eigen, CMake or numpy headers at build time). OpenMP is used when the compiler has
it. When no C compiler works the install still succeeds, without the extension: the build prints
why, and ``tripod.sim.Plant`` then runs the Python plant with one warning naming the reason.
"""

from __future__ import annotations

import os
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

CSRC = os.path.join("tripod", "model", "_csrc")
OPENMP_FLAG = "-fopenmp"
# Two math options that leave IEEE arithmetic otherwise alone (no -ffast-math): the math
# functions need not set errno (sqrt becomes one instruction; sin and cos of one angle are
# shared), and a division by a value used several times may become a multiplication by its
# reciprocal (the generated solves divide many entries by one pivot or determinant). The
# second changes results by rounding only: the equality tests against the Python plant
# (1e-9) hold with margin (docs/compiled_plant.md, "The build"). -ffp-contract=fast (GCC's
# default outside ISO mode, stated so that CFLAGS=-std=c11 cannot drop it) lets the AVX2+FMA
# build of tripod_gen_avx2.c fuse multiplies and adds; the generic build has no FMA to fuse
# with.
MATH_FLAGS = ("-fno-math-errno", "-freciprocal-math", "-ffp-contract=fast")


class OptionalBuildExt(build_ext):
    """Build the extension with OpenMP, else without; never fail the install."""

    def build_extension(self, ext: Extension) -> None:
        try:
            super().build_extension(ext)
            return
        except Exception as exc:  # noqa: BLE001 -- any compiler failure: retry, then report
            first = exc
        if OPENMP_FLAG in ext.extra_compile_args:
            ext.extra_compile_args = [a for a in ext.extra_compile_args if a != OPENMP_FLAG]
            ext.extra_link_args = [a for a in ext.extra_link_args if a != OPENMP_FLAG]
            try:
                super().build_extension(ext)
                print("tripod: built the compiled plant without OpenMP (one thread)",
                      file=sys.stderr)
                return
            except Exception as exc:  # noqa: BLE001
                first = exc
        print("\n" + "=" * 78 + "\ntripod: the compiled plant (C extension tripod.model._ctripod) "
              f"could not be built:\n  {type(first).__name__}: {first}\nThe install goes on "
              "without it; tripod.sim.Plant will use the Python plant (about 100x slower).\n"
              "Install a C compiler (e.g. gcc) and reinstall to get it.\n" + "=" * 78 + "\n",
              file=sys.stderr)


unix = os.name != "nt"
setup(
    ext_modules=[
        Extension(
            "tripod.model._ctripod",
            sources=[os.path.join(CSRC, f) for f in ("plant.c", "tripod_gen.c",
                                                          "tripod_gen_avx2.c")],
            include_dirs=[CSRC],
            extra_compile_args=(["-O3", *MATH_FLAGS, OPENMP_FLAG] if unix else ["/O2"]),
            extra_link_args=([OPENMP_FLAG] if unix else []),
            optional=True,
        )
    ],
    cmdclass={"build_ext": OptionalBuildExt},
)
