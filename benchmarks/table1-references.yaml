# The reference rows of table1.yaml on the cheetah and the ant, made first because they
# fit nothing: untrained maps (random, per seed) and the hand-made maps (once, where the
# pair defines them). The same runs as table1.yaml's (same configs, so the same hashes).
#   morphtransfer bench benchmarks/table1-references.yaml --out results/bench/table1
name: table1-references
pairs: [halfcheetah-3leg, ant-5leg]
methods: [random, handmade]
seeds: 0-4
criteria: [unpaired]
# The cheetah's and the ant's runs keep the settings they were made with: every state entry
# learned (their configs now share some), and the ant's leg 5 copying leg 3 (its config now
# holds it).
pair_set:
  halfcheetah-3leg: ["shared_state.source=[]", "shared_state.target=[]"]
  ant-5leg: ["shared_state.derive=none", "action_prior.source_to_target_signs=[]"]
