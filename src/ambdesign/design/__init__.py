"""Design synthesis: from a failing spec to one that passes, by a constrained optimiser.

Holds the problem file (:mod:`.schema`; extra margins and the tolerance yield
read in :mod:`.constraints`), the documented derived quantities
(:mod:`.quantities`), the evaluation of a population as a chunk of study
variants (:mod:`.evaluate`, through ``study``'s batched path, no second
evaluator) and of a candidate's tolerance yield as chunks of them
(:mod:`.yields`), the pymoo adapter (:mod:`.optimise`), the spec written back
with the chosen values (:mod:`.specedit`), the result and its check
(:mod:`.outputs`) and ``check --suggest`` (:mod:`.suggest`).

Layer: a consumer after ``study/`` (it may import the ground floor, the
topics, ``gates``, ``spec`` and ``study``); before ``plots/ < report/ < cli/``.
pymoo is imported only when an optimisation runs (the ``design`` extra).
"""
