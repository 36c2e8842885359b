# The paper's Fig. 4: alignment error per time step of transferred rollouts, ECC against
# DCC, on halfcheetah-3leg and ant-5leg, 5 seeds (each run's alignment_l2_per_step in
# results.json; the notebooks draw the curves with bands over seeds). These runs are
# also cells of table1.yaml with the same settings, so one bench's runs serve the other
# when both write to the same --out.
#   morphtransfer bench benchmarks/fig4.yaml --workers 2
name: fig4
pairs: [halfcheetah-3leg, ant-5leg]
methods: [ecc-prior, dcc]
seeds: 0-4
criteria: [unpaired]
method_set:
  ecc-prior: [train.effect_loss=l1]
# The cheetah's and the ant's runs keep the settings they were made with: every state entry
# learned (their configs now share some), and the ant's leg 5 copying leg 3 (its config now
# holds it).
pair_set:
  halfcheetah-3leg: ["shared_state.source=[]", "shared_state.target=[]"]
  ant-5leg: ["shared_state.derive=none", "action_prior.source_to_target_signs=[]"]
