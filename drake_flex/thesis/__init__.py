"""The thesis layer: its tables as printed (``printed``), the scenario of
each row (``tables``), the rows run through the sweep machinery
(``reproduce``) and the report beside the thesis (``report``)."""
