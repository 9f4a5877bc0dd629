"""Figures draw from arrays (no physics) and write PNGs; analysis never imports OpenMM."""

import ast
import functools
from pathlib import Path

import numpy as np

import openactive.analysis
import openactive.figures
from openactive.crystal import triangular_lattice
from openactive.figures import (
    plot_correlations,
    plot_displacement_spectrum,
    plot_dynamics,
    plot_order_timeseries,
    plot_site_changes,
    plot_snapshots,
    plot_structure_factor,
    save,
)


def imports(package):
    names = set()
    for path in Path(package.__file__).parent.glob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                names.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom) and node.module:
                names.add(node.module)
    return names


def test_layering():
    assert not any(n.split(".")[0] == "openmm" for n in imports(openactive.analysis))
    fig_imports = imports(openactive.figures)
    assert not any(n.startswith("openactive.analysis") for n in fig_imports)
    assert not any(n.startswith("openmm") for n in fig_imports)
    # matplotlib only lazily, inside functions
    for path in Path(openactive.figures.__file__).parent.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in tree.body:
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                mod = node.module if isinstance(node, ast.ImportFrom) else node.names[0].name
                assert not (mod or "").startswith("matplotlib"), path.name


def test_every_figure_writes_a_png(tmp_path):
    r, box = triangular_lattice(6, 6, 1.0)
    rng = np.random.default_rng(0)
    psi = np.exp(1j * rng.uniform(-np.pi, np.pi, len(r)))
    z = rng.integers(4, 9, len(r))
    plot_snapshots(r, box, psi, psi, z, path=tmp_path / "snap.png")
    q = np.geomspace(0.05, 5, 50)
    save(plot_structure_factor(q, 0.1 + q**2).figure, tmp_path / "sq.png")
    qv = rng.uniform(-3, 3, (100, 2))
    save(plot_displacement_spectrum(qv, 1 / np.sum(qv**2, axis=1)).figure, tmp_path / "uq.png")
    rr = np.linspace(0.05, 5, 50)
    save(plot_correlations(rr, {"C6": np.exp(-rr), "Cq0": rr**-0.3}).figure, tmp_path / "c.png")
    t = np.geomspace(1, 100, 20)
    plot_dynamics(t, 0.1 * t, np.exp(-t / 10), path=tmp_path / "dyn.png")
    save(plot_order_timeseries(t, np.exp(-t / 50)).figure, tmp_path / "ts.png")
    save(plot_site_changes(r, box, rng.choice([0.0, 1.0, 1.73, 2.0, 4.0], len(r))).figure,
         tmp_path / "site.png")
    for name in ("snap", "sq", "uq", "c", "dyn", "ts", "site"):
        data = (tmp_path / f"{name}.png").read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 2000
    assert not list(tmp_path.glob(".*"))


# ----------------------------------------------------------------------------- tissues
@functools.cache
def _tissue():
    """A jtVM tiling after T1s: vertices, cells, box, and the mesh's own cell areas."""
    import openactive

    sim = openactive.Simulation(openactive.Scene(model="jtvm", n_x=6, n_y=6, f=0.6, dt=0.01,
                                                 seed=2))
    sim.run(500)
    mesh = sim.engine.mesh
    assert sim.engine.t1_count > 0
    return mesh.positions.copy(), mesh.cell_vertices.copy(), tuple(mesh.box), mesh.areas()


def _shoelace(p):
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _clip_to_box(poly, box):
    """Sutherland-Hodgman clip of a convex-or-not simple polygon to [0, Lx] x [0, Ly]."""
    out = [tuple(p) for p in poly]
    for axis, bound, keep_below in ((0, 0.0, False), (0, box[0], True), (1, 0.0, False),
                                    (1, box[1], True)):
        def inside(p, axis=axis, bound=bound, keep_below=keep_below):
            return p[axis] <= bound if keep_below else p[axis] >= bound

        src, out = out, []
        for k, cur in enumerate(src):
            prev = src[k - 1]
            if inside(cur) != inside(prev):
                t = (bound - prev[axis]) / (cur[axis] - prev[axis])
                out.append(tuple(prev[d] + t * (cur[d] - prev[d]) for d in range(2)))
            if inside(cur):
                out.append(cur)
        if not out:
            return np.zeros((0, 2))
    return np.array(out)


def test_cell_polygons_tile_the_periodic_box():
    from openactive.figures.tissue import cell_polygons

    vertices, cells, box, areas = _tissue()
    polygons, owner = cell_polygons(vertices, cells, box)
    assert set(owner.tolist()) == set(range(cells.shape[0]))
    assert len(polygons) > cells.shape[0]  # cells crossing the edges have images
    for poly, i in zip(polygons, owner, strict=True):
        # each polygon is cell i: its own area (anticlockwise), its vertices modulo the box
        assert abs(_shoelace(poly) - areas[i]) < 1e-9
        ring = cells[i][cells[i] >= 0]
        np.testing.assert_allclose(np.mod(poly, box), np.mod(vertices[ring], box), atol=1e-9)
    # the drawn pieces inside the box cover it exactly once: their clipped areas sum to Lx Ly
    covered = sum(abs(_shoelace(_clip_to_box(p, box))) for p in polygons if len(p))
    assert abs(covered - box[0] * box[1]) < 1e-8 * box[0] * box[1]


def test_edge_segments_are_minimum_image_edges():
    from openactive.figures.tissue import edge_segments

    vertices, cells, box, _ = _tissue()
    ring = cells[0][cells[0] >= 0]
    edges = np.column_stack([ring, np.roll(ring, -1)])
    segs = edge_segments(vertices, edges, box)
    L = np.asarray(box)
    d = vertices[edges[:, 1]] - vertices[edges[:, 0]]
    d -= L * np.round(d / L)
    lengths = np.hypot(d[:, 0], d[:, 1])
    seg_len = np.hypot(*(segs[:, 1] - segs[:, 0]).T)
    np.testing.assert_allclose(seg_len[: len(edges)], lengths, atol=1e-12)
    assert set(np.round(seg_len, 9)) <= set(np.round(lengths, 9))
    # every segment has an end in the box
    ends_in = np.all((segs >= -1e-12) & (segs <= L + 1e-12), axis=2)
    assert np.all(ends_in.any(axis=1))


def test_tissue_snapshot_and_movie_draw_polygons(tmp_path):
    from matplotlib.collections import LineCollection, PolyCollection
    from PIL import Image

    from openactive.figures import write_movie
    from openactive.figures.tissue import cell_polygons

    vertices, cells, box, _ = _tissue()
    n = cells.shape[0]
    rng = np.random.default_rng(1)
    psi6 = np.exp(1j * rng.uniform(-np.pi, np.pi, n))
    z = (cells >= 0).sum(axis=1)
    t1 = np.array([[cells[0, 0], cells[0, 1]], [cells[3, 2], cells[3, 3]]])
    centroids = rng.uniform(0, 1, (n, 2)) * box
    fig = plot_snapshots(centroids, box, psi6, psi6, z, path=tmp_path / "tissue.png",
                         tissue=(vertices, cells), t1_edges=t1)
    assert (tmp_path / "tissue.png").read_bytes()[:4] == b"\x89PNG"
    _, owner = cell_polygons(vertices, cells, box)
    ax0 = fig.axes[0]
    polys = [c for c in ax0.collections if isinstance(c, PolyCollection)]
    lines = [c for c in ax0.collections if isinstance(c, LineCollection)]
    assert len(polys) == 1 and len(polys[0].get_paths()) == len(owner)
    np.testing.assert_allclose(polys[0].get_array(), np.angle(psi6)[owner])
    assert len(lines) == 1 and len(lines[0].get_segments()) >= 2
    frames = 3
    write_movie(tmp_path / "m.gif", np.stack([centroids] * frames), box,
                np.stack([psi6] * frames), times=np.arange(frames),
                vertices=np.stack([vertices] * frames), cells=np.stack([cells] * frames),
                t1_edges=[t1, t1[:1], np.zeros((0, 2), int)])
    with Image.open(tmp_path / "m.gif") as im:
        assert im.n_frames == frames
