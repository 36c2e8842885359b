# The cheetah's default recipe (dcc-table, full scale) with the torso's entries shared
# (config `shared_state`: G and F copy them, the networks learn the legs), seeds 0-4,
# scored at every checkpoint as in realism-selection.yaml, whose runs of the same seeds
# learn every entry. The torso: the two coordinates, rootz and rooty (observation dims
# 0-3 in both robots) and its three velocities (source 10-12, target 13-15).
#   morphtransfer bench benchmarks/shared-torso.yaml --workers 2
name: shared-torso
pairs: [halfcheetah-3leg]
methods: [dcc-table]
seeds: 0-4
criteria: [realism, unpaired, target-return]
method_set:
  dcc-table: ["shared_state.derive=none", "shared_state.source=[0,1,2,3,10,11,12]", "shared_state.target=[0,1,2,3,13,14,15]"]
