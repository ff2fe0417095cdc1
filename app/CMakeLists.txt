add_executable(meshzipper_cli main.cpp)
set_target_properties(meshzipper_cli PROPERTIES OUTPUT_NAME meshzipper)
target_link_libraries(meshzipper_cli PRIVATE meshzipper::meshzipper CLI11::CLI11 nlohmann_json::nlohmann_json)
meshzipper_warnings(meshzipper_cli)
