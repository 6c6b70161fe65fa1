# A task file as the robot reads it (mmh::mission::loadTaskFile), with nothing of the world in it:
# take the workpiece from station A's top to station C's fixture on the site of config/site.yaml.
# The same `task:` keys make a scenario's task (config/scenarios/transfer_*.yaml).
task:
  jobs:
    - {pick: {station: station_a}, place: {station: station_c}}
  max_time_s: 400
