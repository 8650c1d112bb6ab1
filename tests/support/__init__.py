"""Oracles the tests and benchmarks check production code against; production code never imports them.

reference_belief: the linear belief computed answer by answer, as APReL's code does (slow on purpose);
dense_posterior: the exact linear posterior on small problems by dense sampling of the sphere;
sine_fit: a least-squares sine fit, the PyBullet probe's method (docs/specs/pybullet-notes.md).
"""
