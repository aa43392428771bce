"""The systems layer: the Drake LeafSystems (and the few diagrams of
them) that users wire by port name: the plants over the models
(``plants``), the controllers (``controllers``), the differentiating
filter (``filters``), references, prefilter and disturbance
(``blocks``, ``shaped_reference``), the arm in Meshcat
(``visualization``), the plant's linearisation (``linear``) and the rigid
arm as a MultibodyPlant (``multibody``, the independent check). It knows
the models, not the registry of kinds or the scenarios."""
