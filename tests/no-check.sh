#!/bin/sh
echo "The Check unit-test framework was not found at configure time: install the check package and re-run configure."
exit 99
