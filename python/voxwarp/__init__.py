"""voxwarp: volumetric warps of OpenVDB files, over the shared library libvoxwarp (ctypes).

    import voxwarp
    stats = voxwarp.warp("bend.json", "in.vdb", "out.vdb", threads=4)
    stats = voxwarp.warp({"voxwarp": 1, "warps": [...]}, "in.vdb", "out.vdb", exact=True)

Every failure raises voxwarp.Error whose text is the command's one-line message (without
"voxwarp: "). docs/python.md describes every function.
"""
import ctypes
import json
import os
import warnings

__all__ = ["Error", "NoteWarning", "Volume", "warp", "map", "merge", "preview", "version"]


class Error(Exception):
    """A failure of the library: str(e) is the one-line message; e.result the code's name
    (e.g. "VOXWARP_ERR_BAD_SCENE"), e.exit_status what the command would exit with."""

    def __init__(self, message, result=0, exit_status=1):
        super().__init__(message)
        self.message = message
        self.result = _RESULT_NAMES.get(result, str(result))
        self.exit_status = exit_status


class NoteWarning(UserWarning):
    """A note that is no failure (a grid copied through unchanged)."""


_RESULT_NAMES = {
    0: "VOXWARP_OK", 1: "VOXWARP_ERR_INVALID_ARGUMENT", 2: "VOXWARP_ERR_BAD_SCENE",
    3: "VOXWARP_ERR_BAD_REQUEST", 4: "VOXWARP_ERR_READ", 5: "VOXWARP_ERR_WRITE",
    6: "VOXWARP_ERR_WARP", 7: "VOXWARP_ERR_INTERRUPTED", 8: "VOXWARP_ERR_OUT_OF_MEMORY",
    9: "VOXWARP_ERR_BAD_PARTS",
}


# ---- the library -----------------------------------------------------------------------

def _find_library():
    env = os.environ.get("VOXWARP_LIBRARY")
    if env:
        return env
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        from . import _location
        candidate = os.path.join(here, _location.LIBRARY_DIR, _location.LIBRARY_NAME)
        if os.path.exists(candidate):
            return candidate
        return _location.LIBRARY_NAME  # the dynamic linker's search path
    except ImportError:
        return "libvoxwarp.so.0"


_lib = ctypes.CDLL(_find_library())
_c = ctypes
_PROGRESS = _c.CFUNCTYPE(None, _c.c_void_p, _c.c_uint64, _c.c_uint64)
_NOTE = _c.CFUNCTYPE(None, _c.c_void_p, _c.c_char_p)


class _WarpOptions(_c.Structure):
    _fields_ = [
        ("struct_size", _c.c_size_t), ("sampler", _c.c_int), ("tolerance", _c.c_double),
        ("exact", _c.c_int), ("threads", _c.c_int), ("sample_vectors", _c.c_int),
        ("conserve_mass", _c.c_int), ("grids", _c.POINTER(_c.c_char_p)),
        ("grid_count", _c.c_int), ("frame", _c.c_double), ("max_voxels", _c.c_uint64),
        ("max_memory", _c.c_uint64), ("brick_index", _c.c_int), ("brick_count", _c.c_int),
        ("cancel", _c.POINTER(_c.c_int)), ("progress", _PROGRESS), ("note", _NOTE),
        ("user", _c.c_void_p), ("levelset_finish", _c.c_int), ("clip_to_input", _c.c_int),
    ]


class _Stats(_c.Structure):
    _fields_ = [
        ("struct_size", _c.c_size_t), ("voxels_evaluated", _c.c_uint64),
        ("voxels_active_out", _c.c_uint64), ("mapping_evaluations", _c.c_uint64),
        ("blocks", _c.c_uint64), ("blocks_culled", _c.c_uint64), ("threads", _c.c_int),
        ("region_growths", _c.c_int), ("seconds_read", _c.c_double),
        ("seconds_warp", _c.c_double), ("seconds_write", _c.c_double),
        ("seconds_total", _c.c_double), ("has_inverse", _c.c_int),
        ("inverse_solves", _c.c_uint64), ("unresolved_voxels", _c.c_uint64),
        ("folded_voxels", _c.c_uint64), ("max_residual_voxels", _c.c_double),
        ("leaves_uniform", _c.c_uint64), ("voxels_by_value", _c.c_uint64),
    ]


class _GridInfo(_c.Structure):
    _fields_ = [
        ("struct_size", _c.c_size_t), ("name", _c.c_char_p), ("type_name", _c.c_char_p),
        ("kind", _c.c_int), ("grid_class", _c.c_int), ("active_voxels", _c.c_uint64),
        ("empty", _c.c_int), ("active_min", _c.c_int32 * 3), ("active_max", _c.c_int32 * 3),
        ("voxel_size", _c.c_double * 3), ("index_to_world", (_c.c_double * 4) * 3),
    ]


class _PreviewOptions(_c.Structure):
    _fields_ = [
        ("struct_size", _c.c_size_t), ("grid", _c.c_char_p), ("axis", _c.c_int),
        ("has_slice", _c.c_int), ("slice", _c.c_int), ("density_scale", _c.c_double),
    ]


def _declare(name, restype, *argtypes):
    f = getattr(_lib, name)
    f.restype = restype
    f.argtypes = list(argtypes)
    return f


_P = _c.c_void_p
_version = _declare("voxwarp_version", _c.c_char_p)
_last_message = _declare("voxwarp_last_message", _c.c_char_p)
_exit_status = _declare("voxwarp_result_exit_status", _c.c_int, _c.c_int)
_free = _declare("voxwarp_free", None, _P)
_scene_read = _declare("voxwarp_scene_read", _c.c_int, _c.c_char_p, _c.POINTER(_P))
_scene_parse = _declare("voxwarp_scene_parse", _c.c_int, _c.c_char_p, _c.c_char_p,
                        _c.POINTER(_P))
_scene_free = _declare("voxwarp_scene_free", None, _P)
_volume_open = _declare("voxwarp_volume_open", _c.c_int, _c.c_char_p, _c.POINTER(_P))
_volume_open_memory = _declare("voxwarp_volume_open_memory", _c.c_int, _c.c_char_p,
                               _c.c_size_t, _c.c_char_p, _c.POINTER(_P))
_volume_grid_count = _declare("voxwarp_volume_grid_count", _c.c_int, _P)
_volume_grid_info = _declare("voxwarp_volume_grid_info", _c.c_int, _P, _c.c_int,
                             _c.POINTER(_GridInfo))
_volume_write = _declare("voxwarp_volume_write", _c.c_int, _P, _c.c_char_p)
_volume_close = _declare("voxwarp_volume_close", None, _P)
_options_init = _declare("voxwarp_warp_options_init", None, _c.POINTER(_WarpOptions))
_warp = _declare("voxwarp_warp", _c.c_int, _P, _P, _c.POINTER(_WarpOptions), _c.POINTER(_P),
                 _c.POINTER(_Stats))
_warp_files = _declare("voxwarp_warp_files", _c.c_int, _P, _c.c_char_p, _c.c_char_p,
                       _c.POINTER(_WarpOptions), _c.POINTER(_Stats))
_map_files = _declare("voxwarp_map_files", _c.c_int, _P, _c.c_char_p, _c.c_char_p,
                       _c.POINTER(_WarpOptions), _c.POINTER(_Stats))
_stats_json = _declare("voxwarp_stats_json", _c.c_int, _c.POINTER(_Stats),
                       _c.POINTER(_c.c_void_p))
_merge = _declare("voxwarp_merge", _c.c_int, _c.c_char_p, _c.POINTER(_c.c_char_p), _c.c_int)
_preview_init = _declare("voxwarp_preview_options_init", None, _c.POINTER(_PreviewOptions))
_preview_file = _declare("voxwarp_preview_file", _c.c_int, _c.c_char_p, _c.c_char_p,
                         _c.POINTER(_PreviewOptions))

__version__ = _version().decode()


def version():
    """The library's version, the string `voxwarp --version` prints."""
    return __version__


def _check(result):
    if result != 0:
        raise Error(_last_message().decode("utf-8", "replace"), result, _exit_status(result))


def _path(p):
    return os.fsencode(p)


# ---- scenes ------------------------------------------------------------------------------

class _Scene:
    """A scene handle from a path (str or os.PathLike) or a dict in the scene format."""

    def __init__(self, scene):
        self._h = _P()
        if isinstance(scene, dict):
            _check(_scene_parse(json.dumps(scene).encode(), b"scene", _c.byref(self._h)))
        elif isinstance(scene, (str, bytes, os.PathLike)):
            _check(_scene_read(_path(scene), _c.byref(self._h)))
        else:
            raise TypeError("scene: a path or a dict in the scene format, not %s"
                            % type(scene).__name__)

    def __del__(self):
        if getattr(self, "_h", None):
            _scene_free(self._h)
            self._h = None


# ---- options -----------------------------------------------------------------------------

_SAMPLERS = {"point": 0, "linear": 1, "quadratic": 2}
_LEVELSET_FINISH = {"renormalize": 0, "rebuild": 1}


class _Options:
    """Keyword options -> voxwarp_warp_options_t (kept alive with what it points to)."""

    def __init__(self, grids=None, exact=False, tolerance=0.1, sampler="linear", threads=0,
                 vectors="transform", conserve_mass=False, frame=0.0, max_voxels=0,
                 max_memory=0, brick=None, levelset_finish="renormalize", clip_to_input=False):
        self.c = _WarpOptions()
        _options_init(_c.byref(self.c))
        if sampler not in _SAMPLERS:
            raise ValueError("sampler: expected point, linear or quadratic, got %r" % (sampler,))
        if vectors not in ("transform", "sample"):
            raise ValueError("vectors: expected transform or sample, got %r" % (vectors,))
        if levelset_finish not in _LEVELSET_FINISH:
            raise ValueError("levelset_finish: expected renormalize or rebuild, got %r"
                             % (levelset_finish,))
        self.c.sampler = _SAMPLERS[sampler]
        self.c.tolerance = float(tolerance)
        self.c.exact = 1 if exact else 0
        self.c.threads = int(threads)
        self.c.sample_vectors = 1 if vectors == "sample" else 0
        self.c.conserve_mass = 1 if conserve_mass else 0
        self.c.frame = float(frame)
        self.c.max_voxels = int(max_voxels)
        self.c.max_memory = int(max_memory)
        self.c.levelset_finish = _LEVELSET_FINISH[levelset_finish]
        self.c.clip_to_input = 1 if clip_to_input else 0
        if grids is not None:
            if isinstance(grids, str):
                grids = [grids]
            self._grids = (_c.c_char_p * len(grids))(*[g.encode() for g in grids])
            self.c.grids = _c.cast(self._grids, _c.POINTER(_c.c_char_p))
            self.c.grid_count = len(grids)
        if brick is not None:
            k, n = brick
            self.c.brick_index, self.c.brick_count = int(k), int(n)
        self.notes = []
        self._note = _NOTE(lambda user, line: self.notes.append(line.decode("utf-8", "replace")))
        self.c.note = self._note

    def warn(self):
        for line in self.notes:
            warnings.warn(line, NoteWarning, stacklevel=3)


def _stats_dict(stats):
    text = _c.c_void_p()
    _check(_stats_json(_c.byref(stats), _c.byref(text)))
    try:
        return json.loads(_c.string_at(text).decode())
    finally:
        _free(text)


def _new_stats():
    s = _Stats()
    s.struct_size = _c.sizeof(_Stats)
    return s


# ---- functions ---------------------------------------------------------------------------

def _run_files(fn, scene, in_path, out_path, options):
    """warp and map: one call of voxwarp_warp_files or voxwarp_map_files, stats as a dict."""
    s = _Scene(scene)
    o = _Options(**options)
    stats = _new_stats()
    result = fn(s._h, _path(in_path), _path(out_path), _c.byref(o.c), _c.byref(stats))
    o.warn()
    _check(result)
    return _stats_dict(stats)


def warp(scene, in_path, out_path, **options):
    """Warps the file in_path by `scene` (a path or a dict) into out_path (atomically) and
    returns the --stats dictionary. Options (as the command's): grids=[names], exact,
    tolerance, sampler ("point" | "linear" | "quadratic"), threads, vectors ("transform" |
    "sample"), conserve_mass, frame, max_voxels, max_memory (bytes), brick=(K, N),
    levelset_finish ("renormalize" | "rebuild"), clip_to_input."""
    return _run_files(_warp_files, scene, in_path, out_path, options)


def map(scene, in_path, map_path, **options):
    """Writes the warp of in_path by `scene` as a displacement grid to map_path (as `voxwarp
    map`): D(y) - y in world units over the warp's output voxels. A scene
    {"type": "field", "file": map_path} applies it. Options as for warp (no brick); returns
    the --stats dictionary."""
    return _run_files(_map_files, scene, in_path, map_path, options)


def merge(out_path, parts):
    """Joins the parts written by warp(..., brick=(K, N)), K = 1..N, into out_path."""
    parts = [_path(p) for p in parts]
    arr = (_c.c_char_p * len(parts))(*parts)
    _check(_merge(_path(out_path), arr, len(parts)))


_AXES = {"x": 0, "y": 1, "z": 2, 0: 0, 1: 1, 2: 2}


def preview(in_path, out_path, grid=None, axis="z", slice=None, density_scale=1.0):
    """A picture of one grid: an EXR, or a PNG when out_path ends in .png (as `voxwarp
    preview`). slice=INDEX shows the raw values of one slice instead of a render."""
    o = _PreviewOptions()
    _preview_init(_c.byref(o))
    if axis not in _AXES:
        raise ValueError("axis: expected x, y or z, got %r" % (axis,))
    o.axis = _AXES[axis]
    o.grid = grid.encode() if grid is not None else None
    if slice is not None:
        o.has_slice, o.slice = 1, int(slice)
    o.density_scale = float(density_scale)
    _check(_preview_file(_path(in_path), _path(out_path), _c.byref(o)))


_KINDS = {0: "float", 1: "vec3", 2: "other"}
_CLASSES = {0: "unknown", 1: "level set", 2: "fog volume", 3: "staggered"}


class Volume:
    """The grids of a .vdb file, opened from a path or from bytes, or a warp's result.

        v = voxwarp.Volume("in.vdb")                 # or Volume.from_bytes(data, "name")
        out, stats = v.warp(scene, threads=2)
        out.write("out.vdb")
    """

    def __init__(self, path=None, _handle=None):
        self._h = _P()
        if _handle is not None:
            self._h = _handle
        else:
            _check(_volume_open(_path(path), _c.byref(self._h)))

    @classmethod
    def from_bytes(cls, data, name="memory"):
        h = _P()
        data = bytes(data)
        _check(_volume_open_memory(data, len(data), name.encode(), _c.byref(h)))
        return cls(_handle=h)

    @property
    def grids(self):
        """One dict per grid: name, type, kind, class, active_voxels, bbox, voxel_size."""
        out = []
        for i in range(_volume_grid_count(self._h)):
            g = _GridInfo()
            g.struct_size = _c.sizeof(_GridInfo)
            _check(_volume_grid_info(self._h, i, _c.byref(g)))
            out.append({
                "name": g.name.decode(), "type": g.type_name.decode(),
                "kind": _KINDS.get(g.kind, "other"), "class": _CLASSES.get(g.grid_class),
                "active_voxels": g.active_voxels,
                "bbox": None if g.empty else (tuple(g.active_min), tuple(g.active_max)),
                "voxel_size": tuple(g.voxel_size),
                "index_to_world": [list(row) for row in g.index_to_world],
            })
        return out

    def warp(self, scene, **options):
        """Warps this volume (opened from a file or bytes) by `scene`; returns
        (Volume, stats dict). Options as for voxwarp.warp."""
        s = _Scene(scene)
        o = _Options(**options)
        stats = _new_stats()
        h = _P()
        result = _warp(s._h, self._h, _c.byref(o.c), _c.byref(h), _c.byref(stats))
        o.warn()
        _check(result)
        return Volume(_handle=h), _stats_dict(stats)

    def write(self, path):
        _check(_volume_write(self._h, _path(path)))

    def close(self):
        if self._h:
            _volume_close(self._h)
            self._h = _P()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        if getattr(self, "_h", None):
            self.close()
