"""A project file can at worst be refused: links out of the file, external raw storage, virtual
datasets, foreign filters, sizes the bytes cannot hold, FIFOs; flipped bits in sizing figures
and sweep tables are damage; stored NaN is damage. Every case through the command line: exit
2, one line naming the dataset, nothing read from outside the file."""
import os
import signal
import shutil
from contextlib import contextmanager

import h5py
import numpy as np
import pytest

from mbmap.engine.errors import ProjectFileError
from mbmap.projects import h5file


@contextmanager
def deadline(seconds=20):
    """Fail instead of hanging (a FIFO open that blocks)."""
    def fire(*_):
        raise TimeoutError("blocked")
    old = signal.signal(signal.SIGALRM, fire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _edit(path, fn):
    with h5py.File(path, "r+") as f:
        fn(f)


def _refused(cli, path, *fragments, commands=("info", "export", "run")):
    for command in commands:
        argv = {"info": ["info", path], "run": ["run", path],
                "export": ["export", path, "--csv", path.parent / "out.csv"]}[command]
        with deadline():
            code, _, err = cli(*argv)
        assert code == 2, (command, err)
        assert err.count("\n") == 1 and "Traceback" not in err and "internal error" not in err, err
        for fragment in fragments:
            assert fragment in err, (command, fragment, err)
    assert not (path.parent / "out.csv").exists()


def _secret(tmp_path):
    outside = tmp_path / "outside.bin"
    outside.write_bytes(np.arange(201 * 5, dtype="<f8").tobytes())
    return outside


def _swap(g, name, make):
    attrs = dict(g[name].attrs)
    del g[name]
    make(g, name).attrs.update(attrs)


def test_external_raw_storage_is_refused(t3_file, tmp_path, cli):
    outside = _secret(tmp_path)
    _edit(t3_file, lambda f: _swap(f["results/default"], "effort", lambda g, n: g.create_dataset(
        n, shape=(201, 5), dtype="<f8", external=[(str(outside), 0, h5py.h5f.UNLIMITED)])))
    _refused(cli, t3_file, "/results/default/effort", "external raw storage", str(outside))


def test_external_link_and_soft_link_are_refused(t3_file, tmp_path, cli):
    other = tmp_path / "other.h5"
    shutil.copyfile(t3_file, other)

    def link(f):
        del f["results/default/effort"]
        f["results/default/effort"] = h5py.ExternalLink(str(other), "/results/default/effort")
    _edit(t3_file, link)
    _refused(cli, t3_file, "/results/default/effort", "external link", str(other))
    shutil.copyfile(other, t3_file)

    def soft(f):
        del f["results/default/effort"]
        f["results/default/effort"] = h5py.SoftLink("/results/default/power")
    _edit(t3_file, soft)
    _refused(cli, t3_file, "/results/default/effort", "soft link")


def test_external_link_to_a_fifo_does_not_block(t3_file, tmp_path, cli):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    _edit(t3_file, lambda f: f.__setitem__("results/extra", h5py.ExternalLink(str(fifo), "/x")))
    _refused(cli, t3_file, "external link", commands=("info",))


def test_virtual_dataset_is_refused(t3_file, tmp_path, cli):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["x"] = np.ones((201, 5))

    def make(g, name):
        layout = h5py.VirtualLayout(shape=(201, 5), dtype="f8")
        layout[:] = h5py.VirtualSource(str(other), "x", shape=(201, 5))
        return g.create_virtual_dataset(name, layout)
    _edit(t3_file, lambda f: _swap(f["results/default"], "effort", make))
    _refused(cli, t3_file, "/results/default/effort", "virtual dataset")


def test_a_filter_mbmap_does_not_write_is_refused(t3_file, cli):
    _edit(t3_file, lambda f: _swap(f["results/default"], "effort", lambda g, n: g.create_dataset(
        n, data=np.ones((201, 5)), compression="lzf")))
    _refused(cli, t3_file, "/results/default/effort", "filter 32000")


def test_huge_declared_sizes_are_refused_before_reading(t3_file, cli):
    def declare(g, n):        # 3e8 x 6 samples declared, no chunk written: 14 GB from a small file
        return g.create_dataset(n, shape=(300_000_000, 6), dtype="f8", chunks=(2048, 6),
                                compression="gzip", fletcher32=True)
    _edit(t3_file, lambda f: _swap(f["results/default"], "effort", declare))
    assert os.path.getsize(t3_file) < 5e6
    _refused(cli, t3_file, "/results/default/effort", "declares 14.4 GB")


def test_a_fifo_or_device_as_project_is_refused(tmp_path, cli):
    fifo = tmp_path / "p.h5"
    os.mkfifo(fifo)
    with deadline():
        code, _, err = cli("info", fifo)
    assert code == 2 and "not a regular file (a FIFO)" in err
    with deadline():
        code, _, err = cli("info", "/dev/zero")
    assert code == 2 and "a character device" in err


def test_a_flipped_bit_in_a_sizing_figure_is_damage(t3_file, cli):
    def flip(f):
        d = f["results/default/sizing/peak_effort"]
        a = d[()]
        a.view(np.uint64)[1] ^= np.uint64(1 << 52)          # 29.52 -> 21.52-like: one bit
        d[...] = a
    _edit(t3_file, flip)
    _refused(cli, t3_file, "/results/default/sizing/peak_effort", "checksum", commands=("info",))


def test_a_flipped_bit_in_a_sweep_table_is_damage(t3_fresh, cli):
    from .test_sweep import forearm
    from mbmap.projects.sweep_run import define_sweep, run_sweep
    define_sweep(t3_fresh, forearm())
    run_sweep(t3_fresh, serial=True)

    def flip(f):
        d = f["sweeps/forearm/figures"]
        a = d[()]
        a.view(np.uint64)[0, 0] ^= np.uint64(1 << 60)
        d[...] = a
    _edit(t3_fresh, flip)
    _refused(cli, t3_fresh, "/sweeps/forearm/figures", "checksum", commands=("info",))


def test_stored_nan_is_damage_and_never_copied(t3_file, cli):
    def poison(f):
        d = f["results/default/effort"]
        a = d[()]
        a[7, 2] = np.nan
        d[...] = a
    _edit(t3_file, poison)
    code, _, err = cli("export", t3_file, "--csv", t3_file.parent / "o.csv")
    assert code == 2 and "/results/default/effort" in err and "not finite" in err and "sample 7" in err
    p = h5file.load_project(t3_file)
    with pytest.raises(ProjectFileError, match="effort: stored value nan at sample 7"):
        h5file.save_project(p, t3_file.parent / "copy.h5")    # carrying it would copy the NaN
    assert not (t3_file.parent / "copy.h5").exists()
    with pytest.raises(ProjectFileError, match="not finite"):
        h5file.read_result(t3_file, "default")
    code, _, err = cli("run", t3_file, "-t", "default")    # recomputing it replaces the damage
    assert code == 0, err
    assert np.isfinite(h5file.read_result(t3_file, "default").arrays["effort"]).all()


def test_a_damaged_chunk_is_not_copied_by_a_run(t3_file, cli):
    p = h5file.load_project(t3_file)
    p.add_trajectory("second", p.trajectories["default"])
    h5file.save_project(p, t3_file)
    with h5py.File(t3_file, "r") as f:
        offset = f["results/default/effort"].id.get_chunk_info(0).byte_offset
    raw = bytearray(t3_file.read_bytes())
    raw[offset + 40] ^= 0x10
    t3_file.write_bytes(bytes(raw))
    before = t3_file.read_bytes()
    code, _, err = cli("run", t3_file, "-t", "second")      # keeps 'default': must read it first
    assert code == 2 and "/results/default/effort" in err and "damaged" in err, err
    assert t3_file.read_bytes() == before
