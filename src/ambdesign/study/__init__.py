"""Design studies: tolerance yield (Monte Carlo) and design-space exploration (grids).

Holds the study file (:mod:`.schema`), sampling (:mod:`.sampling`), the
batched evaluation of variants through the analyses and gates of ``check``
(:mod:`.evaluate`), the statistics (:mod:`.aggregate`) and the backends that
run chunks in-process or on a Dask cluster (:mod:`.backends`).

Layer: a consumer after ``spec/`` (it builds and validates variants like a
spec) and ``gates/``; before ``plots/ < report/ < cli/``. It may import the
ground floor, the topics, ``gates`` and ``spec``; nothing below imports it.
Dask and pyarrow are imported only when a cluster or a Parquet table is asked
for (the ``study`` extra).
"""
