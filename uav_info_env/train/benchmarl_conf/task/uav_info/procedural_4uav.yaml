# Suite v2's entry procedural_4uav as a BenchMARL task (uav_info_env.train.benchmarl.suite_task):
#   python -m benchmarl.run algorithm=mappo task=uav_info/procedural_4uav task.max_steps=200
# suite and entry name the entry; the other keys are uav_info_env.parallel_env's arguments
# (null: the scenario's own value).
suite: v2
entry: procedural_4uav
max_steps: 1200
dynamics: null
action_kind: null
