"""The compiled layer: any closed diagram of scalar-generic systems traced
into Drake's symbolic expressions (``tracing``, ``error_coordinates``),
kept as one graph of distinct nodes (``expression_graph``), written as C
(``codegen``, built by ``native``) or as CasADi functions
(``casadi_trace``) and integrated by the ``backends``. It knows Drake's
systems framework and nothing of an arm or a law."""
