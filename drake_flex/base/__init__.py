"""The base layer: what every other layer may use, and which imports none
of them: one-line errors (``errors``), the interrupt rule
(``interrupts``), lazy public names (``lazy``), checks of values
(``checks``) and the small dense linear algebra that serves numbers and
Drake's symbolic expressions alike (``linalg``)."""
