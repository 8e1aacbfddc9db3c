"""The Python module over libvoxwarp (docs/python.md), checked against the voxwarp command
and OpenVDB's own reading (tests/reference/vw_ref compare). Run by ctest (python.pytest)
with PYTHONPATH, VOXWARP_LIBRARY, VOXWARP, VW_REF and VW_SCRATCH set."""
import ctypes
import json
import os
import shutil
import subprocess
import warnings

import pytest

import voxwarp

VOXWARP = os.environ["VOXWARP"]
VW_REF = os.environ["VW_REF"]

ROTATE = {"voxwarp": 1, "warps": [{"type": "affine", "matrix": [
    [0.8660254, -0.5, 0, 0.0123], [0.5, 0.8660254, 0, -0.031], [0, 0, 1, 0.047]]}]}
BEND = {"voxwarp": 1, "warps": [{"type": "features", "features": [
    {"kind": "segment", "source": {"from": [-1, 0, 0], "to": [0, 0, 0]},
     "target": {"from": [-1, 0.3, 0], "to": [0, 0, 0]}},
    {"kind": "point", "source": {"origin": [0.5, 0, 0]}, "target": {"origin": [0.6, 0.1, 0]}}]}]}


@pytest.fixture(scope="module")
def work():
    d = os.environ.get("VW_SCRATCH") or "/tmp/vw_pytest"
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    subprocess.run([VW_REF, "make", "fog-sphere", os.path.join(d, "fog.vdb"), "--radius", "1.0",
                    "--voxel", "0.05"], check=True)
    subprocess.run([VW_REF, "make", "multi", os.path.join(d, "multi.vdb")], check=True)
    for name, scene in (("rotate.json", ROTATE), ("bend.json", BEND)):
        with open(os.path.join(d, name), "w") as f:
            json.dump(scene, f)
    return d


def cli(*args):
    return subprocess.run([VOXWARP, *args], capture_output=True, text=True)


def same_volume(a, b):
    return subprocess.run([VW_REF, "compare", a, b, "--tol", "0"],
                          capture_output=True).returncode == 0


def test_version_is_the_commands():
    assert "voxwarp " + voxwarp.__version__ == cli("--version").stdout.strip()
    assert voxwarp.version() == voxwarp.__version__


@pytest.mark.parametrize("scene", ["rotate", "bend"])
def test_warp_equals_the_command(work, scene):
    path = os.path.join(work, scene + ".json")
    fog = os.path.join(work, "fog.vdb")
    ref = os.path.join(work, scene + "_cli.vdb")
    assert cli("warp", path, fog, ref, "--quiet").returncode == 0
    for source in (path, BEND if scene == "bend" else ROTATE):
        out = os.path.join(work, scene + "_py.vdb")
        stats = voxwarp.warp(source, fog, out, threads=2)
        assert same_volume(out, ref)
        for key in ("voxels_evaluated", "voxels_active_out", "mapping_evaluations", "threads"):
            assert isinstance(stats[key], int)
        assert stats["threads"] == 2
        assert set(stats["seconds"]) == {"read", "warp", "write", "total"}
        assert stats["voxels_active_out"] > 1000


def test_map_equals_the_command_and_applies_as_a_field(work):
    fog = os.path.join(work, "fog.vdb")
    bend = os.path.join(work, "bend.json")
    ref = os.path.join(work, "map_cli.vdb")
    out = os.path.join(work, "map_py.vdb")
    assert cli("map", bend, fog, ref, "--quiet").returncode == 0
    stats = voxwarp.map(BEND, fog, out)
    assert same_volume(out, ref)
    assert stats["voxels_active_out"] > 1000
    field = {"voxwarp": 1, "warps": [{"type": "field", "file": out}]}
    via, direct = os.path.join(work, "via_map.vdb"), os.path.join(work, "direct.vdb")
    voxwarp.warp(field, fog, via)
    voxwarp.warp(BEND, fog, direct)
    assert subprocess.run([VW_REF, "compare", via, direct, "--tol", "1e-4", "--max-mismatch",
                           "8"], capture_output=True).returncode == 0
    with pytest.raises(voxwarp.Error) as e:
        voxwarp.map(BEND, fog, out, brick=(1, 2))
    assert "brick" in str(e.value)


def test_stats_equal_the_commands_stats_file(work):
    fog = os.path.join(work, "fog.vdb")
    path = os.path.join(work, "bend.json")
    assert cli("warp", path, fog, os.path.join(work, "s.vdb"), "--quiet", "--exact",
               "--stats", os.path.join(work, "s.json")).returncode == 0
    with open(os.path.join(work, "s.json")) as f:
        from_cli = json.load(f)
    stats = voxwarp.warp(path, fog, os.path.join(work, "s_py.vdb"), exact=True)
    assert set(stats) == set(from_cli)
    for key in ("voxels_evaluated", "voxels_active_out", "mapping_evaluations", "blocks"):
        assert stats[key] == from_cli[key]


def test_stats_of_an_older_caller_are_read(work):
    """voxwarp_stats_json reads a statistics struct as far as its struct_size reaches: one
    built against the first header (before leaves_uniform) or the second (before
    voxels_by_value) is accepted, a smaller one not."""
    later = ("leaves_uniform", "voxels_by_value")
    for known in (0, 1):
        fields = [f for f in voxwarp._Stats._fields_ if f[0] not in later[known:]]
        Old = type("OldStats", (ctypes.Structure,), {"_fields_": fields})
        old = Old()
        old.struct_size = ctypes.sizeof(Old)
        old.blocks = 7
        if known:
            old.leaves_uniform = 5
        text = ctypes.c_void_p()
        as_new = ctypes.cast(ctypes.pointer(old), ctypes.POINTER(voxwarp._Stats))
        assert voxwarp._stats_json(as_new, ctypes.byref(text)) == 0
        got = json.loads(ctypes.string_at(text).decode())
        voxwarp._free(text)
        assert got["blocks"] == 7 and got["leaves_uniform"] == 5 * known
        assert got["voxels_by_value"] == 0
    old.struct_size = ctypes.sizeof(Old) - 16
    assert voxwarp._stats_json(as_new, ctypes.byref(text)) != 0


def test_options(work):
    fog = os.path.join(work, "fog.vdb")
    multi = os.path.join(work, "multi.vdb")
    rot = os.path.join(work, "rotate.json")
    for py, args in ((dict(sampler="point"), ["--sampler", "point"]),
                     (dict(exact=True), ["--exact"]),
                     (dict(tolerance=0.5), ["--tolerance", "0.5"]),
                     (dict(grids=["temperature"]), ["--grid", "temperature"]),
                     (dict(conserve_mass=True, sampler="quadratic"),
                      ["--conserve-mass", "--sampler", "quadratic"])):
        src = multi if "grids" in py else fog
        ref = os.path.join(work, "opt_cli.vdb")
        out = os.path.join(work, "opt_py.vdb")
        assert cli("warp", rot, src, ref, "--quiet", *args).returncode == 0
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", voxwarp.NoteWarning)  # multi's int grid
            voxwarp.warp(rot, src, out, **py)
        assert same_volume(out, ref), py


def test_levelset_finish_and_clip_options(work):
    """The options added after the first release of the struct (read by struct_size):
    each gives the command's output, and each changes it (so it is not ignored)."""
    sphere = os.path.join(work, "ls.vdb")
    subprocess.run([VW_REF, "make", "levelset-sphere", sphere, "--radius", "1.0", "--voxel",
                    "0.05"], check=True)
    stretch = {"voxwarp": 1, "warps": [{"type": "affine", "matrix": [
        [1.3, 0, 0, 0.2], [0, 0.8, 0, 0], [0, 0, 1, 0]]}]}
    path = os.path.join(work, "stretch.json")
    with open(path, "w") as f:
        json.dump(stretch, f)
    outs = {}
    for py, args in ((dict(levelset_finish="rebuild"), ["--levelset-finish", "rebuild"]),
                     (dict(levelset_finish="renormalize"), []),
                     (dict(clip_to_input=True), ["--clip-to-input"])):
        ref = os.path.join(work, "lsopt_cli.vdb")
        out = os.path.join(work, "lsopt_py_%d.vdb" % len(outs))
        assert cli("warp", path, sphere, ref, "--quiet", *args).returncode == 0
        voxwarp.warp(stretch, sphere, out, **py)
        assert same_volume(out, ref), py
        outs[tuple(py.items())] = out
    rebuilt, renormalized, clipped = outs.values()
    assert not same_volume(rebuilt, renormalized)
    assert not same_volume(clipped, renormalized)
    with pytest.raises(ValueError):
        voxwarp.warp(stretch, sphere, os.path.join(work, "x.vdb"), levelset_finish="mesh")


def test_notes_are_warnings(work):
    with pytest.warns(voxwarp.NoteWarning, match='grid "flags"'):
        voxwarp.warp(ROTATE, os.path.join(work, "multi.vdb"), os.path.join(work, "n.vdb"))


def test_errors_carry_the_commands_line(work):
    fog = os.path.join(work, "fog.vdb")
    bad = os.path.join(work, "bad.json")
    with open(bad, "w") as f:
        f.write('{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1, 0, 0]]}]}')
    cases = [(bad, fog, "out.vdb"), (os.path.join(work, "rotate.json"), "nothere.vdb", "out.vdb"),
             (os.path.join(work, "rotate.json"), fog, "/no/such/folder/out.vdb")]
    for scene, src, out in cases:
        out = out if out.startswith("/") else os.path.join(work, out)
        r = cli("warp", scene, src, out, "--quiet")
        assert r.returncode in (1, 2)
        with pytest.raises(voxwarp.Error) as e:
            voxwarp.warp(scene, src, out)
        assert "voxwarp: " + str(e.value) == r.stderr.strip()
        assert e.value.exit_status == r.returncode
        assert not os.path.exists(out)
    with pytest.raises(voxwarp.Error) as e:
        voxwarp.warp(ROTATE, fog, os.path.join(work, "x.vdb"), grids=["nosuch"])
    assert 'no grid named "nosuch"' in str(e.value) and e.value.exit_status == 2
    with pytest.raises(voxwarp.Error) as e:
        voxwarp.warp({"voxwarp": 1, "warps": [{"type": "twirl"}]}, fog, os.path.join(work, "x.vdb"))
    assert str(e.value).startswith("scene: warps[0].type: unknown warp type")
    assert e.value.result == "VOXWARP_ERR_BAD_SCENE"
    with pytest.raises(voxwarp.Error, match="tolerance must be > 0"):
        voxwarp.warp(ROTATE, fog, os.path.join(work, "x.vdb"), tolerance=0)
    with pytest.raises(ValueError):
        voxwarp.warp(ROTATE, fog, os.path.join(work, "x.vdb"), sampler="cubic")
    with pytest.raises(TypeError):
        voxwarp.warp(42, fog, os.path.join(work, "x.vdb"))


def test_bricks_merge_to_the_whole(work):
    fog = os.path.join(work, "fog.vdb")
    whole = os.path.join(work, "whole.vdb")
    voxwarp.warp(BEND, fog, whole)
    parts = [os.path.join(work, "brick%d.vdb" % k) for k in (1, 2, 3)]
    for k, part in enumerate(parts, 1):
        voxwarp.warp(BEND, fog, part, brick=(k, 3))
    merged = os.path.join(work, "merged.vdb")
    voxwarp.merge(merged, reversed(parts))
    assert same_volume(merged, whole)
    with pytest.raises(voxwarp.Error, match="brick 2/3 is missing") as e:
        voxwarp.merge(merged + "x", [parts[0], parts[2]])
    assert e.value.result == "VOXWARP_ERR_BAD_PARTS"


def test_volume_from_memory(work):
    fog = os.path.join(work, "fog.vdb")
    with open(fog, "rb") as f:
        data = f.read()
    v = voxwarp.Volume.from_bytes(data, "fog in memory")
    (g,) = v.grids
    assert g["name"] == "density" and g["kind"] == "float" and g["class"] == "fog volume"
    assert g["active_voxels"] > 1000 and abs(g["voxel_size"][0] - 0.05) < 1e-12
    out, stats = v.warp(ROTATE, threads=1)
    v.close()  # the result keeps what it needs
    assert out.grids[0]["active_voxels"] == stats["voxels_active_out"]
    out.write(os.path.join(work, "mem.vdb"))
    voxwarp.warp(ROTATE, fog, os.path.join(work, "file.vdb"))
    assert same_volume(os.path.join(work, "mem.vdb"), os.path.join(work, "file.vdb"))
    with pytest.raises(voxwarp.Error, match="^truncated: corrupt VDB file: unexpected end of file"):
        voxwarp.Volume.from_bytes(data[: len(data) // 2], "truncated")
    with pytest.raises(voxwarp.Error, match="^junk: not a VDB file"):
        voxwarp.Volume.from_bytes(b"hello", "junk")
    with pytest.raises(voxwarp.Error, match="itself a warp's result"):
        out.warp(ROTATE)


def test_preview(work):
    png = os.path.join(work, "p.png")
    voxwarp.preview(os.path.join(work, "fog.vdb"), png, axis="x")
    with open(png, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(voxwarp.Error, match="no grid named"):
        voxwarp.preview(os.path.join(work, "fog.vdb"), png + ".exr", grid="nosuch")
