"""A robot's collision bodies and the self-collision pairs derived from its model.

Bodies: each chain link with collision meshes, as the convex hull (trimesh) of its meshes in
the link frame (built once per mesh set and kept), then the sponge box. A hull contains its
mesh, so checks with it are conservative.

Pairs (:func:`self_collision_pairs`): every two bodies except

- adjacent ones: in one rigid group (links welded by fixed joints, e.g. the flange and the
  sponge) or in two groups one joint apart. They share a joint and always touch;
- hull artefacts: pairs whose hulls touch in some of ``robot.self_collision_samples``
  uniformly random configurations (seeded) while their real meshes (fcl BVH models, exact
  triangles) never do in any of them. Such a pair cannot collide, and checking its hulls
  would reject configurations that are free (on the iiwa, links 5 and 7 when |q6| > 1.96
  rad: the hull of link 5 fills its fork).

A pair that never touches in the sample is kept: the sample shows no more than that it is
rare. The result is cached per robot model (a hash of the URDF, the meshes, the sponge box
and the sample size) in the process and on disk under :func:`tamp_wipe.core.cache.cache_dir`.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from collections.abc import Sequence
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING

import fcl
import numpy as np

from tamp_wipe.core.cache import cache_dir, write_cached
from tamp_wipe.motion.chain import robot_chain
from tamp_wipe.robots import RobotDescription
from tamp_wipe.robots.urdf import CollisionMesh

if TYPE_CHECKING:
    import trimesh

_VERSION = 1
"""Bumped when the derivation changes (invalidates the disk cache)."""

SAMPLE_SEED = 0
"""Seed of the random configurations the pairs are derived from."""


@lru_cache(maxsize=64)
def _mesh(meshes: tuple[CollisionMesh, ...]) -> trimesh.Trimesh:
    """A link's meshes in the link frame (scaled, placed), as one mesh."""
    import trimesh

    parts = []
    for m in meshes:
        mesh = trimesh.load(m.path, force="mesh")
        mesh.apply_scale(m.scale)  # type: ignore[union-attr]  # load() is typed as Geometry
        mesh.apply_transform(m.origin)  # type: ignore[union-attr]
        parts.append(mesh)
    if len(parts) == 1:
        return parts[0]  # type: ignore[return-value]  # load() is typed as Geometry
    out: trimesh.Trimesh = trimesh.util.concatenate(parts)  # type: ignore[assignment]
    return out


@lru_cache(maxsize=64)
def link_hull(meshes: tuple[CollisionMesh, ...]) -> trimesh.Trimesh:
    """Convex hull of a link's collision meshes in the link frame (built once, kept)."""
    hull: trimesh.Trimesh = _mesh(meshes).convex_hull
    return hull


def body_names(robot: RobotDescription) -> tuple[str, ...]:
    """The collision bodies: the links with meshes, base first, then the sponge."""
    return tuple(name for name, _ in robot.collision_links) + (robot.sponge_link,)


def adjacent_pairs(robot: RobotDescription) -> frozenset[tuple[str, str]]:
    """Body pairs in one rigid group or in two groups one joint apart (names in body order)."""
    group = {robot.base_link: 0}
    edges: set[tuple[int, int]] = set()
    for j in robot.chain_joints:
        if j.kind == "fixed":
            group[j.child] = group[j.parent]
        else:
            group[j.child] = len(set(group.values()))
            edges.add((group[j.parent], group[j.child]))
    names = body_names(robot)
    out = set()
    for a, b in itertools.combinations(names, 2):
        ga, gb = group[a], group[b]
        if ga == gb or (ga, gb) in edges or (gb, ga) in edges:
            out.add((a, b))
    return frozenset(out)


def _convex(mesh: trimesh.Trimesh) -> fcl.CollisionObject:
    faces = np.hstack([np.full((len(mesh.faces), 1), 3), mesh.faces]).ravel()
    return fcl.CollisionObject(fcl.Convex(np.asarray(mesh.vertices, dtype=float), len(mesh.faces), faces))


def _bvh(mesh: trimesh.Trimesh) -> fcl.CollisionObject:
    m = fcl.BVHModel()
    m.beginModel(len(mesh.vertices), len(mesh.faces))
    m.addSubModel(np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64))
    m.endModel()
    return fcl.CollisionObject(m)


def pair_contacts(
    robot: RobotDescription, sponge_size_m: Sequence[float], n: int, seed: int = SAMPLE_SEED
) -> dict[tuple[str, str], tuple[int, int]]:
    """How often each non-adjacent pair's hulls and real meshes touch in ``n`` random configurations.

    Configurations are uniform within the joint limits (seeded); the sponge is a box either way.

    Returns:
        (body a, body b) in body order -> (hull contacts, mesh contacts).
    """
    import trimesh

    chain = robot_chain(robot)
    names = body_names(robot)
    rows = [chain.link_index(nm) for nm in names]
    box = trimesh.creation.box(extents=np.asarray(sponge_size_m, dtype=float))
    meshes = [_mesh(m) for _, m in robot.collision_links] + [box]
    hulls = [_convex(link_hull(m)) for _, m in robot.collision_links] + [_convex(box)]
    exact = [_bvh(m) for m in meshes]
    adjacent = adjacent_pairs(robot)
    pairs = [(i, j) for i, j in itertools.combinations(range(len(names)), 2)
             if (names[i], names[j]) not in adjacent]
    counts = {p: [0, 0] for p in pairs}
    req = fcl.CollisionRequest()
    qs = np.random.default_rng(seed).uniform(chain.lower_rad, chain.upper_rad, size=(n, chain.n_dof))
    for poses in chain.link_poses_batch(qs)[:, rows]:
        for objs in (hulls, exact):
            for o, T in zip(objs, poses, strict=True):
                o.setTransform(fcl.Transform(T[:3, :3], T[:3, 3]))
        for i, j in pairs:
            if fcl.collide(hulls[i], hulls[j], req, fcl.CollisionResult()):
                counts[(i, j)][0] += 1
                if fcl.collide(exact[i], exact[j], req, fcl.CollisionResult()):
                    counts[(i, j)][1] += 1
    return {(names[i], names[j]): (h, m) for (i, j), (h, m) in counts.items()}


def self_collision_pairs(
    robot: RobotDescription, sponge_size_m: Sequence[float]
) -> tuple[tuple[str, str], ...]:
    """The body pairs a self-collision check tests (see the module docstring), body order.

    Args:
        robot: The arm.
        sponge_size_m: The sponge box's extents (x, y, z) [m].
    """
    return _cached_pairs(robot, tuple(round(float(v), 6) for v in sponge_size_m))


def _fingerprint(robot: RobotDescription, sponge: tuple[float, ...]) -> str:
    h = hashlib.sha256(f"{_VERSION}|{robot.self_collision_samples}|{SAMPLE_SEED}|{sponge}|".encode())
    h.update(Path(robot.urdf_path).read_bytes())
    h.update(np.round(robot.base_transform(), 9).tobytes())
    for _, meshes in robot.collision_links:
        for m in meshes:
            h.update(Path(m.path).read_bytes())
    return h.hexdigest()[:20]


@lru_cache(maxsize=8)
def _cached_pairs(robot: RobotDescription, sponge: tuple[float, ...]) -> tuple[tuple[str, str], ...]:
    folder = cache_dir()
    path = folder / f"selfpairs-{robot.name}-{_fingerprint(robot, sponge)}.json" if folder else None
    if path is not None and path.is_file():
        try:
            return tuple((str(a), str(b)) for a, b in json.loads(path.read_text(encoding="utf-8")))
        except (OSError, ValueError, TypeError):
            pass  # damaged: derive again and replace it
    counts = pair_contacts(robot, sponge, robot.self_collision_samples)
    pairs = tuple(p for p, (hull, mesh) in counts.items() if not (hull > 0 and mesh == 0))
    if path is not None:
        _save(path, pairs)
    return pairs


def _save(path: Path, pairs: tuple[tuple[str, str], ...]) -> None:
    """Write the pairs to the disk cache (atomically; an unwritable cache is skipped)."""
    write_cached(path, lambda fh: fh.write(json.dumps([list(p) for p in pairs]).encode("utf-8")))
