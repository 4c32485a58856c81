"""How ltlsym is run: many specs in parallel (:mod:`.batch`) and the command
line (:mod:`.cli`), the top of the layers. Nothing is imported here, so that
``python -m ltlsym`` loads the batch machinery only for ``ltlsym check``."""
