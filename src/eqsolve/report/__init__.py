"""What a run produces: the stability summary, the results document, files and figures.

stability.py  the stability summary of a GZ curve (pure numpy)
document.py   the results document (curve.json, --json)
files.py      the files below --out DIR (atomic writes), the table CSV and curve.png
figures.py    the engineering GZ figure (curve.png, Curve.plot, the report's figure page)
pdf/          report.pdf (--report), laid out by reportlab
table.py      text lines of the two-sided summary for the terminal table

levers.py   heeling levers drawn on a GZ curve: their intercepts and the areas between
maximum.py  the maximum of a GZ curve between its states, and the angle where it occurs
straps.py   strap loads: every strap of the file per state, each one's maximum, the
            study's heaviest, straps.csv
vtk.py      the VTK files of --export-meshes: the fields of every state for ParaView
            (docs/cli.md)
criteria/   stability criteria as data (docs/criteria.md): a criteria file, and its
            verdicts on a curve
"""
