"""The Go1 emulator: a simulated Go1 behind Unitree's low-level UDP protocol, for tests and the bench.

It is the one component that joins the two backends: the wire, the safety checks and the real-time
helpers of hal/go1 in front, the simulator's PyBullet world and virtual hand of hal/sim behind.
Neither backend imports it; `quadshake robot emulate` (cli) runs it.

- ``motor``: what each motor applies for a LowCmd (the motor law, friction, tauEst noise);
- ``plant``: the PyBullet Go1 stepped once per control period, with the virtual person's hand;
- ``server``: the UDP server on its own 1 kHz clock, its fault injection and counters.
"""
