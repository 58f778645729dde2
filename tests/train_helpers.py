"""What the drivetrain tests share: the example trains' files, the values they read from them, and the
torsional chain of a train written from its file (not from the code)."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
TWO_STAGE = ROOT / "scenarios" / "transmissions" / "two_stage.toml"
IDLER = ROOT / "scenarios" / "transmissions" / "idler.toml"
#: the spur gears' pressure angle (the files leave it at its default, 20 deg; zero profile shift at the
#: standard centre distance: the working angle is the same)
ALPHA = math.radians(20.0)
#: operating point of the two-stage runs: the reducer's rated output torque and the motor's speed
TORQUE_NM = 150.0
SPEED_RPM = 1450.0
#: table samples per mesh period: 32, prime to the two-stage reducer's 61 and 19 mesh periods per turn of
#: its mid shaft, so that 32 positions over that turn see each mesh at every one of its samples once
POSITIONS = 32


def train_data(path: Path) -> dict:
    """The transmission file as a mapping."""
    return tomllib.loads(path.read_text())


def gears_of(data: dict) -> dict[str, dict]:
    """The file's gears by name."""
    return {g["name"]: g for g in data["gears"]}


def base_radius_m(gear: dict) -> float:
    """r_b = m z cos(alpha) / 2 [m] of a gear of the file."""
    return gear["module_m"] * gear["teeth"] * math.cos(ALPHA) / 2.0


def tangent_mesh_stiffness(table) -> float:
    """A mesh's tangent stiffness along its line of action averaged over its period [N/m], from its
    table's samples: the loaded samples' tangent stiffnesses summed and divided by the samples per period."""
    k = table.curve("stiffness_n_per_m")
    loaded = table.curve("force_n") > 0.0
    return float(k[loaded].sum()) / table.positions_per_pitch


def torsional_chain(data: dict, train, k_mesh: dict[str, float]):
    """Names, inertias (n,), stiffness (n, n) and each mesh's stiffness matrix of the rotations: every node
    of every shaft in the file's order, then the load.

    Node inertias from the file (the node's own, the bearing's at it, the gear's on it: the gear's from
    its tooth geometry as the train holds it); the shafts' torsion springs between consecutive nodes;
    the drive's coupling to ground (the imposed rotation), the load's coupling to the load inertia; each
    mesh k_m v v^T with v = r_b on its two gears' rotations (the approach of its flanks).
    """
    names = [n["name"] for s in data["shafts"] for n in s["nodes"]] + ["load"]
    index = {name: i for i, name in enumerate(names)}
    inertia = np.zeros(len(names))
    for s in data["shafts"]:
        for node in s["nodes"]:
            inertia[index[node["name"]]] += node.get("inertia_kg_m2", 0.0)
    for b in data["bearings"]:
        inertia[index[b["node"]]] += b["node_inertia_kg_m2"]
    for gear in data["gears"]:
        inertia[index[gear["node"]]] += train.gear(gear["name"]).gear.inertia_kg_m2
    inertia[index["load"]] = data["load"]["inertia_kg_m2"]
    k = np.zeros((len(names), len(names)))

    def spring(a, b, value):
        i, j = index[a], index[b]
        k[np.ix_([i, j], [i, j])] += value * np.array([[1.0, -1.0], [-1.0, 1.0]])

    for s in data["shafts"]:
        nodes = [n["name"] for n in s["nodes"]]
        for a, b, seg in zip(nodes[:-1], nodes[1:], s["segments"], strict=True):
            spring(a, b, seg["torsion_stiffness_n_m_per_rad"])
    drive = index[data["drive"]["node"]]
    k[drive, drive] += data["drive"]["coupling"]["torsion_stiffness_n_m_per_rad"]
    spring(data["load"]["node"], "load", data["load"]["coupling"]["torsion_stiffness_n_m_per_rad"])
    gears = gears_of(data)
    per_mesh = {}
    for m in data["meshes"]:
        a, b = gears[m["driver"]], gears[m["driven"]]
        v = np.zeros(len(names))
        v[index[a["node"]]] = base_radius_m(a)
        v[index[b["node"]]] = base_radius_m(b)
        per_mesh[m["name"]] = k_mesh[m["name"]] * np.outer(v, v)
        k += per_mesh[m["name"]]
    return names, inertia, k, per_mesh
