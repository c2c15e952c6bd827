"""Derive the RM-10 link inertials written into mjcf/rm10.xml (run: python mjcf/tools/rm10_inertials.py).

Each link is approximated by a uniform solid cylinder of the Table III mass,
with the length, radius, axis and centre of mass listed below (estimates for a
10 kg-payload arm of the RM-10's size; see mjcf/README.md). The inertia about
the centre of mass is the cylinder's, m r^2 / 2 about its axis and
m (3 r^2 + L^2) / 12 about the two others, in the link's body frame.
"""

MASS = (38.65, 51.80, 84.10, 33.89, 7.36, 5.00)  # Table III, kg
# (axis in the body frame, length m, radius m, centre of mass in the body frame m)
SHAPE = (
    ("z", 0.60, 0.18, (0.05, 0.0, 0.30)),  # turret: column up to the shoulder, offset 0.15 m forward
    ("x", 0.75, 0.12, (0.30, 0.0, 0.10)),  # upper arm along a2, shoulder motor offset along the axis
    ("y", 0.45, 0.16, (0.10, 0.12, 0.0)),  # elbow housing and rear forearm with the wrist motors
    ("z", 0.55, 0.09, (0.0, 0.0, 0.35)),  # forearm tube (roll), along d4
    ("z", 0.16, 0.07, (0.0, 0.02, 0.0)),  # wrist pitch housing
    ("z", 0.10, 0.06, (0.0, 0.0, 0.05)),  # flange and roll housing, along d6
)

if __name__ == "__main__":
    for i, (m, (axis, L, r, com)) in enumerate(zip(MASS, SHAPE), start=1):
        ax = m * r**2 / 2
        perp = m * (3 * r**2 + L**2) / 12
        diag = [ax if a == axis else perp for a in "xyz"]
        print(f"link{i}: mass={m:g} pos=\"{com[0]:g} {com[1]:g} {com[2]:g}\" diaginertia=\"{diag[0]:.4g} {diag[1]:.4g} {diag[2]:.4g}\"")
