affmap_test(affmap_robot_replay_test
  SOURCES replay_robot_test.cpp
  LINKS affmap_robot_replay affmap_engine_perception LABELS robot)
