# The robot in a fleet: VDA 5050 v2.0 over MQTT (orders in, state out). Pure order logic in
# OrderBook, the runtime in Agv, the broker link in MqttLink (Eclipse Paho C++).
find_package(PahoMqttCpp REQUIRED)
find_path(VALIJSON_INCLUDE_DIR valijson/validator.hpp REQUIRED)
mmh_module(fleet
  SOURCES src/messages.cpp src/order_book.cpp src/agv.cpp src/mqtt_link.cpp
  PUBLIC_DEPS mmh::mission nlohmann_json::nlohmann_json
  PRIVATE_DEPS PahoMqttCpp::paho-mqttpp3)
target_include_directories(mmh_fleet SYSTEM PRIVATE ${VALIJSON_INCLUDE_DIR})
