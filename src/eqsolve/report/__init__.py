"""What a run produces: the stability summary, the results document, files and figures.

stability.py  the stability summary of a GZ curve (pure numpy)
document.py   the results document (curve.json, --json)
files.py      the files below --out DIR (atomic writes), the table CSV and curve.png
figures.py    the engineering GZ figure (curve.png, Curve.plot, the report's figure page)
pdf.py        report.pdf (--report)
table.py      text lines of the two-sided summary for the terminal table
"""
