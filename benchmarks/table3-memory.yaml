# Memory of a Table III 20,000-trajectory fit without its two hours: the 20,000 row's seed-0 data
# (read from the data cache that table3.yaml's run wrote) fitted for 200 steps a phase.
#   /usr/bin/time -v morphtransfer bench benchmarks/table3-memory.yaml --out /tmp/t3mem --data-cache DIR
name: table3-memory
pairs: [halfcheetah-3leg]
methods: [ecc-prior]
seeds: [0]
criteria: [unpaired]
set: [train.effect_loss=l1, train.iterations=1, train.phase1_steps=200, train.phase2_steps=200,
      inverse_dynamics.steps=200, train.select_every=100, train.log_every=100]
sweep:
  data.episodes: [20000]
pair_set: {halfcheetah-3leg: ["shared_state.source=[]", "shared_state.target=[]"]}
