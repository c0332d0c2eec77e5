"""Builds the extension vita._vita through the project's CMake (target vita_python) for pip.

`pip install --no-build-isolation .` configures build/python-wheel with -DVITA_PYTHON=ON for the
running interpreter (only the module: no tests, examples, benchmarks or programs) and copies the
extension into the package. VITA_CMAKE_ARGS adds CMake arguments; VITA_JOBS sets the parallelism.
"""
import os
import pathlib
import shlex
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class cmake_build_ext(build_ext):
    def build_extension(self, ext):
        build = ROOT / "build" / "python-wheel"
        configure = ["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                     "-DVITA_PYTHON=ON", "-DVITA_WITH_TORCH=ON", f"-DPython3_EXECUTABLE={sys.executable}",
                     "-DVITA_BUILD_TESTS=OFF", "-DVITA_BUILD_BENCH=OFF", "-DVITA_BUILD_EXAMPLES=OFF",
                     "-DVITA_BUILD_APPS=OFF", "-DVITA_INSTALL=OFF"]
        if shutil.which("ninja"):
            configure += ["-G", "Ninja"]
        if shutil.which("ccache"):
            configure += ["-DCMAKE_CXX_COMPILER_LAUNCHER=ccache"]
        configure += shlex.split(os.environ.get("VITA_CMAKE_ARGS", ""))
        subprocess.check_call(configure)
        subprocess.check_call(["cmake", "--build", str(build), "--target", "vita_python",
                               "-j", os.environ.get("VITA_JOBS", str(os.cpu_count() or 1))])
        built = next((build / "python" / "vita").glob("_vita*.so"))
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


setup(ext_modules=[Extension("vita._vita", sources=[])], cmdclass={"build_ext": cmake_build_ext})
