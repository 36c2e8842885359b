# The cheetah's default recipe at full scale (dcc-table, realism selection, the torso's
# entries shared as its config says: G and F copy them, the networks learn the legs),
# seeds 0-4, scored at every checkpoint as in realism-selection.yaml, whose runs of the
# same seeds learn every entry. The torso: the two coordinates, rootz and rooty (observation
# dims 0-3 in both robots) and its three velocities (source 10-12, target 13-15).
#   morphtransfer bench benchmarks/shared-torso.yaml --workers 2
name: shared-torso
pairs: [halfcheetah-3leg]
methods: [dcc-table]
seeds: 0-4
criteria: [realism, unpaired, target-return]
