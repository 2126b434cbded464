"""Builds the saccade Python module through the project's CMake build (the
engine and app/python only) and packages build/pip/python/saccade."""

import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.path.join(ROOT, "build", "pip")
        jobs = os.environ.get("SACCADE_JOBS", str(os.cpu_count() or 2))
        subprocess.check_call(["cmake", "-S", ROOT, "-B", build, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                               "-DSACCADE_GUI=OFF", "-DSACCADE_TESTS=OFF", "-DSACCADE_BENCH=OFF",
                               "-DPython3_EXECUTABLE=" + sys.executable])
        subprocess.check_call(["cmake", "--build", build, "--parallel", jobs, "--target", "_saccade"])  # and saccade-cli
        package = os.path.join(build, "python", "saccade")
        out = os.path.join(os.path.abspath(os.path.dirname(self.get_ext_fullpath(ext.name))))
        os.makedirs(out, exist_ok=True)
        for f in os.listdir(package):
            shutil.copy2(os.path.join(package, f), os.path.join(out, f))


setup(packages=["saccade"], package_dir={"saccade": "app/python/saccade"},
      ext_modules=[Extension("saccade._saccade", sources=[])], cmdclass={"build_ext": CMakeBuild})
