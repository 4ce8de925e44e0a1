# populated per tool/example
