# Suite v2's entry clutter_3 as a BenchMARL task (uav_info_env.train.benchmarl.suite_task):
#   python -m benchmarl.run algorithm=mappo task=uav_info/clutter_3 task.max_steps=200
# suite and entry name the entry; the other keys are uav_info_env.parallel_env's arguments
# (null: the scenario's own value).
suite: v2
entry: clutter_3
max_steps: 1200
dynamics: null
action_kind: null
