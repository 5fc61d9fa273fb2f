# `snakemake --report results/report.html`: every output flagged with report() (tables,
# figures, mesh previews), captions from workflow/report/, this page as the front matter.


report: "../report/workflow.rst"
