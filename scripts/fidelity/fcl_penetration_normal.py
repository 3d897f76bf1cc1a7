"""Which way FCL's contact normal points when a robot mesh penetrates a capsule, as EXOTica queries it.

EXOTica's `CollisionSceneFCLLatest::ComputeDistance` calls `fcl::collide(robot, obstacle)` and, in
collision, stores `normal1 = -contact.normal`; `SmoothCollisionDistance` then builds its Jacobian from
`normal1`. If FCL's normal points from the first object (the robot) to the second (the obstacle), as FCL
documents, `normal1` points out of the obstacle into the robot and the coded gradient of a penetrating
robot points deeper in: the assumption behind `dynamics::CollisionJacobian::Exotica` (docs/warmstart.md,
"The authors' formulation"). This script checks the direction with FCL itself (python-fcl, libccd and
FCL's own GJK), on a flat hexagonal prism (a stand-in for the hector quadrotor's hull) against the maze's x
capsule (radius 0.4, 10 m tip to tip).

    pip install numpy python-fcl==0.7.0.11
    python scripts/fidelity/fcl_penetration_normal.py

Prints, per pose and solver, the deepest contact's normal and its projection on the direction from the
robot's centre to the capsule's axis: positive means robot -> obstacle (the third pose is 1 cm clear, for
contrast). Measured 2026-12-21 with python-fcl 0.7.0.11: libccd +0.023 and +0.814, FCL's GJK +0.814 and
+0.673, never negative; the deepest contact of a mesh is a triangle's, so its normal can also lie nearly
along the capsule's axis (the +0.023 case): EXOTica's coded direction inside an obstacle is never the way
out, and our model (exactly the way in) is its idealisation.
"""

import numpy as np
import fcl


def hexagonal_prism(radius=0.4, z_low=-0.18, z_high=0.04):
    angles = np.linspace(0, 2 * np.pi, 7)[:-1]
    top = [[radius * np.cos(a), radius * np.sin(a), z_high] for a in angles]
    bottom = [[radius * np.cos(a), radius * np.sin(a), z_low] for a in angles]
    vertices = np.array(top + bottom + [[0, 0, z_high], [0, 0, z_low]])
    triangles = []
    for i in range(6):
        j = (i + 1) % 6
        triangles += [[i, j, 12], [6 + j, 6 + i, 13], [i, 6 + i, j], [j, 6 + i, 6 + j]]
    mesh = fcl.BVHModel()
    mesh.beginModel(len(vertices), len(triangles))
    mesh.addSubModel(vertices, np.array(triangles))
    mesh.endModel()
    return mesh


def main():
    mesh = hexagonal_prism()
    # FCL capsules lie along z: a quarter turn about y lays this one along x (quaternion w, x, y, z).
    quarter_turn_y = np.array([np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0])
    capsule = fcl.CollisionObject(fcl.Capsule(0.4, 9.2), fcl.Transform(quarter_turn_y, np.zeros(3)))
    for position in ([3.0, 0.3, 0.0], [3.0, 0.0, 0.5], [1.0, 0.0, -0.45]):
        robot = fcl.CollisionObject(mesh, fcl.Transform(np.array(position)))
        for name, solver in (("libccd", fcl.GJKSolverType.GST_LIBCCD), ("fcl-gjk", fcl.GJKSolverType.GST_INDEP)):
            request = fcl.CollisionRequest(num_max_contacts=1000, enable_contact=True, gjk_solver_type=solver)
            result = fcl.CollisionResult()
            fcl.collide(robot, capsule, request, result)
            if not result.contacts:
                print(f"{position} {name}: no collision")
                continue
            deepest = max(result.contacts, key=lambda c: abs(c.penetration_depth))
            normal = np.array(deepest.normal)
            centre = np.array(position)
            to_obstacle = np.array([centre[0], 0.0, 0.0]) - centre
            projection = normal @ to_obstacle / np.linalg.norm(to_obstacle)
            print(
                f"{position} {name}: {len(result.contacts)} contacts, deepest normal {np.round(normal, 3)}, "
                f"projection on robot -> obstacle {projection:+.3f}"
            )


if __name__ == "__main__":
    main()
