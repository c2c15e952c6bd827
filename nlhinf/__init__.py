"""nlhinf: MuJoCo physics-in-the-loop benchmark of nonlinear H-infinity robot controllers.

The controllers are those of Ortega, Vargas, Vivas and Rubio (2005), "Robustness
improvement of a nonlinear H-infinity controller for robot manipulators via
saturation functions", J. Robotic Systems 22(8). See README.md.
"""

__version__ = "0.1.0"
