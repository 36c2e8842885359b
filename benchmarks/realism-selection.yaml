# Does state realism choose the checkpoint, and the fit, that a target-return oracle would?
# The cheetah's default recipe (dcc-table, full scale), 15 seeds, each fit scored at every
# checkpoint by state realism (the transferred policy's translated states against the
# source policy's own; no reward read), by the held-out cycle terms (unpaired, the
# recipe's default) and by the target return (3 episodes, the oracle): one fit serves the
# three runs. Seeds 3S..3S+2 are the members of an ensemble of three run with --seed S
# (ensemble.members=3), so the bench also says what ensemble.pick: realism gives at full
# scale (benchmarks/checkpoint_study.py --bench --groups 3).
#   morphtransfer bench benchmarks/realism-selection.yaml --workers 2
name: realism-selection
pairs: [halfcheetah-3leg]
methods: [dcc-table]
seeds: 0-14
criteria: [realism, unpaired, target-return]
# The cheetah's runs keep the settings they were made with: every state entry learned (its config
# now shares the torso's).
pair_set: {halfcheetah-3leg: ["shared_state.source=[]", "shared_state.target=[]"]}
