"""The calibration tool (`tpvrt calibrate`): size, orientation, datum and placement of a 3D model.

model.py loads a mesh and edits its calibration (the format of tpvrt/viz/assets.py), placement.py
puts the datum on the earth, fgxml.py writes a FlightGear wrapper XML, nudge.py is the keyboard
window, view.py the rerun view, cli.py the subcommand.
"""
