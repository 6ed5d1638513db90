# What the processes share, one library per layer (dependencies point down only):
#   core/     apiary_core     the numerical core: Eigen, SLEEF and std only
#   yaml/     apiary_yaml     YAML scenario and preset files -> the core's structs
#   dds/      apiary_dds      DDS adapters: participants, QoS, IDL <-> core, the worker farm
#   process/  apiary_process  process plumbing: signals, child processes, log sinks
add_subdirectory(core)
add_subdirectory(yaml)
add_subdirectory(dds)
add_subdirectory(process)
