"""quadshake: handshake-preference studies with a Unitree Go1 quadruped."""

__version__ = "0.1.0"
