"""What a solved problem is shown as: text reports (:mod:`.report`), pictures
(:mod:`.viz`, maps by :mod:`.mapviz`) and a map plan's waypoints
(:mod:`.waypoints`). Nothing is imported here, so that loading one of them
loads no other (matplotlib only for pictures)."""
