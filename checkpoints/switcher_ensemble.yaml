# Shipped weight: how it was made (commands + commit rebuild it) and how it was chosen.
release:
  what: 'the switcher of Ours since session 18, the mean of three switchers (EnsembleSwitcher(reduce=mean)):
    checkpoints/vision_controller.pt''s own switcher (psi), session 12''s round-2 crop switcher (the crop member
    shipped in sessions 12-17) and the crop member of session 18''s room run (CropSwitcher, the view''s centre at 2x,
    own CNN + psi, trained on families_room)'
  rebuild: 'two commands at commit 9be0df7 or later: (1) python recipes/train_switcher.py collect.rounds=2
    combine_with_own=mean collect.scenario=families_room output_dir=runs/s18/switcher
    export_path=docs/runs/families/room/switcher_ensemble.pt progress=false (68 min on the 2-core machine; the
    committed file was exported to runs/s18/switcher and copied, its yaml beside it); (2) python
    docs/runs/families/room/three_members.py checkpoints/switcher_ensemble.pt (seconds; reads only committed files
    and rewrites this file byte for byte). The session-12 member rebuilds with docs/runs/families/crop_switcher/round2/crop_switcher.yaml''s
    command'
  budget: 'switcher-only supervision, the vision and pose controllers frozen as shipped: 128k world-steps for
    each crop member (256 training worlds x 500 steps, seeds 20000+; families for the session-12 member,
    families_room for the session-18 one), 256k in all; the controllers'' phase-2 budget (296k) is that of MV and
    SV+P, which have no switcher'
  chosen_on: 'validation worlds only: 30 x 500-step episodes per validation map, seed 1000000, episodes running on
    after a loss, paired per world against the two-member ensemble (docs/runs/families/room/README.md, session 18);
    the two-member ensemble of the room run alone was worse (mean 2.78) and was not shipped; no test map was
    evaluated before the choice'
  gate: 'Ours runs this switcher followed by StillViewGate (pamc_torchrl/modules/motion.py, 8 lags) and the pose
    side''s LastSeenMemory with start_at_aim=True, as in sessions 15-17; nothing else changed'
  validation:
    ours_mean_error_deg: {random_room: 2.30, hall: 1.97, square: 1.77, street: 1.95, courtyard: 2.73, corridor: 3.87,
      market: 2.25, mean: 2.41}
    ours_success_rate: {random_room: 0.997, hall: 0.997, square: 0.991, street: 0.988, courtyard: 0.991,
      corridor: 0.964, market: 0.996}
    gate_specificity: {random_room: 0.950, hall: 0.965, square: 0.807, street: 0.983, courtyard: 0.871,
      corridor: 0.929, market: 0.847}
    gate_recall: {random_room: 0.965, hall: 0.958, square: 0.977, street: 0.962, courtyard: 0.985, corridor: 0.878,
      market: 0.962}
    session16_mean_error_deg: {random_room: 2.37, hall: 2.08, square: 1.71, street: 1.89, courtyard: 2.71, corridor: 4.20,
      market: 2.28, mean: 2.46}
    session16_success_rate: {random_room: 0.993, hall: 0.993, square: 0.993, street: 0.989, courtyard: 0.990,
      corridor: 0.969, market: 0.995}
  test_maps:
    protocol: make table (recipes/make_table.py resume=true; 10 x 500-step episodes per test map, seed 0, 4 cameras,
      80x80); evaluated once for this release, after every choice; docs/results.md
    row: Ours (vision_controller.pt + this switcher with StillViewGate + pose_controller.pt with LastSeenMemory)
    mean_error_deg: {garden: 2.58, urban_city: 3.22, parking_deck: 2.49, atrium: 2.31, mean: 2.65}
    success_rate: {garden: 0.977, urban_city: 0.935, parking_deck: 0.984, atrium: 0.986, mean: 0.970}
    gate_specificity: {garden: 0.845, urban_city: 0.997, parking_deck: 0.904, atrium: 0.732}
    session16_mean_error_deg: {garden: 2.59, urban_city: 3.26, parking_deck: 2.69, atrium: 2.15, mean: 2.67}
    session16_success_rate: {garden: 0.977, urban_city: 0.935, parking_deck: 0.975, atrium: 0.989, mean: 0.969}
    session16_gate_specificity: {garden: 0.853, urban_city: 0.997, parking_deck: 0.886, atrium: 0.757}
members:
  - what: the vision file's own switcher (LearnedSwitcher on psi)
    file: checkpoints/vision_controller.pt (head own)
  - what: session 12's round-2 crop switcher, trained on families
    file: docs/runs/families/crop_switcher/round2/crop_switcher.pt
    how_made: docs/runs/families/crop_switcher/round2/crop_switcher.yaml (command, commit, seed 20000, budget)
  - what: session 18's crop member, trained on families_room
    file: docs/runs/families/room/switcher_ensemble.pt (members[1])
    how_made: docs/runs/families/room/switcher_ensemble.yaml (command, commit, seed 20000, budget)
command: python docs/runs/families/room/three_members.py checkpoints/switcher_ensemble.pt
seed: 20000  # both crop members' training worlds (seeds 20000+); the combination draws nothing
