# DexGraspNet's released ShadowHand grasps of the three sample objects in
# ../shared/data, evaluated with the hand model they were made with; and the
# same grasps with the palm moved 3 cm back along its approach, which a
# success metric must tell apart from the real ones.
suite: dexgraspnet-sample
benchmarks:
  - name: dexgraspnet
    root: ../../shared/data/dexgraspnet_sample
    split: sample
hands:
  - name: dgn-shadow
    source: ../../shared/data/hands/dexgraspnet_shadow/shadow_hand_wrist_free.xml
    asset_root: ../../shared/data/hands/dexgraspnet_shadow/meshes
methods:
  - dataset
  - {name: dataset, variant: palm-3cm-back, palm_backoff: 0.03}
protocol: dexgraspnet
