"""Studies built on the solvers: many curves and what is derived from them.

pressure.py  the curve at several bag pressures, and rigid bags
design.py    the least bag pressure whose curve meets a required righting moment
comparison.py the rigid-bag drainage curve of a run (--compare rigid)
"""
