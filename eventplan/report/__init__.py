"""The main job's report: ``summary.json`` (:mod:`.summary`), its figures (:mod:`.figures`)
and the self-contained page ``index.html`` rendered from it (:mod:`.page`)."""
