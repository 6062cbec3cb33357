scenario: a
scenario: b
