"""Sub-commands of the ``snnctrl`` CLI, one module each."""
