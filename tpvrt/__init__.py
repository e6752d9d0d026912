"""tpvrt: a real-time Task-Pilot-Vehicle (TPV) flight simulator.

A facsimile pilot (decision-making plus nested-loop controller) flies multi-segment flight tasks
(from TOML task files) with any vehicle math model, linear or nonlinear; see README.md.
"""

__version__ = "0.1.0"
