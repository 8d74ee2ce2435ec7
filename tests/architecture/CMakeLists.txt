# The architecture test: runs on a configured tree, needs no build (docs/contributing.md).
add_test(NAME architecture
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_architecture.py
                 --source ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR})
# The checker catches one injected violation of each kind (so `architecture` can fail).
add_test(NAME architecture.self_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_architecture.py
                 --source ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR} --self-test)
