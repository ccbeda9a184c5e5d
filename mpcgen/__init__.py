"""mpcgen: embedded C solvers for the MIT Cheetah convex MPC, generated from a robot model."""

__version__ = "0.1.0"
