# experiment (layer 7, under cli): the experiment runner (docs/EXPERIMENT.md) — the design and the
# per-participant plans (design), the durable SQLite store and the export (store), the HTTP
# server of the participant page (server).
foreach(sub design store server simulate)
  add_subdirectory(${sub})
endforeach()
