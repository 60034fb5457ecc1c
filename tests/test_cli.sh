echo "test_cli: 0 passed, 0 failed"
