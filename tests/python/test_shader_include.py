"""ppj.shader_include_dir(): the installed package carries the shader definitions, and a shader
that includes only them compiles. (That such a shader writes the bits of ppj.generate is the
ctest embedding.glsl_example_on_vulkan, which runs one on the Vulkan driver.)"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

import ppj

ROOT = Path(__file__).resolve().parents[2]
NAMES = ("pj1", "owen", "pmj02", "padding", "sobol", "float")


def test_shader_include_dir_holds_the_definitions() -> None:
    include = Path(ppj.shader_include_dir())
    assert include.is_dir()
    for name in NAMES:
        installed = include / "ppj" / f"{name}.glsl"
        assert installed.read_bytes() == (ROOT / "core" / "shaders" / f"{name}.glsl").read_bytes(), name
    # The backend's own kernels are not part of the include tree.
    assert not (include / "ppj" / "ppj_generate.comp").exists()


@pytest.mark.parametrize(
    ("header", "call"),
    [
        ("pj1", "pj1_sample(pj1_key(p.x, p.y), p.z)"),
        ("pmj02", "pmj02_sample(pmj02_key(p.x, p.y), p.z)"),
        ("padding", "uvec2(ppj_padding_index(ppj_padding_pair(p.x, p.y, 1u), p.z))"),
        ("sobol", "sobol1_pair_sample(p.x, p.y, 3u, p.z)"),
        ("float", "floatBitsToUint(ppj_float32(p.xy))"),
    ],
)
def test_a_shader_including_only_the_header_compiles(tmp_path: Path, header: str, call: str) -> None:
    glslang = shutil.which("glslangValidator")
    if glslang is None:
        pytest.skip("glslangValidator is not installed (scripts/install-deps.sh build)")
    shader = tmp_path / "user.comp"
    shader.write_text(
        "#version 450\n"
        "#extension GL_GOOGLE_include_directive : require\n"
        f'#include "ppj/{header}.glsl"\n'
        "layout(local_size_x = 1) in;\n"
        "layout(std430, binding = 0) buffer Io { uvec4 p; uvec2 xy; };\n"
        f"void main() {{ xy = {call}; }}\n"
    )
    args = [glslang, "--quiet", "-V", "--target-env", "vulkan1.1", "-I" + ppj.shader_include_dir()]
    done = subprocess.run(
        [*args, "-o", str(tmp_path / "user.spv"), str(shader)], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stdout + done.stderr
    assert (tmp_path / "user.spv").stat().st_size > 0
    # Without the include directory the same shader does not compile: the test is not vacuous.
    failed = subprocess.run(
        [*args[:-1], "-o", str(tmp_path / "no.spv"), str(shader)], capture_output=True, text=True, check=False
    )
    assert failed.returncode != 0
