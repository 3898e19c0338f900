# make            builds controller;  make run FMU_DIR=/tmp/LambdaArm
CXX ?= c++
CXXFLAGS ?= -std=c++17 -Wall -Wextra -Werror -O2 -g
FMU_DIR ?= /tmp/LambdaArm

controller: controller.cpp lambda_arm.hpp
	$(CXX) $(CXXFLAGS) $< -o $@ -ldl

run: controller
	./controller $(FMU_DIR)

clean:
	rm -f controller

.PHONY: run clean
