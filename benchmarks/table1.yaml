# The paper's Table I on the three locomotion pairs: every method, 5 seeds, 10 evaluation
# episodes each, both selection criteria (reward-free, and the target-return oracle the
# paper's numbers come from), and a column beyond the paper (dcc-table: DCC's state map
# with the joint table as the action maps). 213 runs; a run's two criteria share one fit,
# so 90 fits (the random and hand-made rows train nothing) of 8-20 min each on one core:
# run it with --workers (or --ray ADDRESS) and let it resume.
#   morphtransfer bench benchmarks/table1.yaml --workers 2
name: table1
pairs: [halfcheetah-3leg, swimmer-4link, ant-5leg]
methods: [ecc, ecc-nosym, ecc-prior, cyclegan, dcc, dcc-table, random, handmade]
seeds: 0-4
criteria: [unpaired, target-return]
method_set:
  ecc-prior: [train.effect_loss=l1]   # the public code's recipe (--preset public-code)
# The runs keep the settings they were made with: every state entry learned (the pairs' configs
# now share some), the swimmer's joint 3 copying joint 1 and the ant's leg 5 copying leg 3
# (their configs now hold them).
pair_set:
  halfcheetah-3leg: ["shared_state.source=[]", "shared_state.target=[]"]
  swimmer-4link: ["shared_state.derive=none", "action_prior.source_to_target_signs=[]", "action_prior.held_blend=[]"]
  ant-5leg: ["shared_state.derive=none", "action_prior.source_to_target_signs=[]"]
