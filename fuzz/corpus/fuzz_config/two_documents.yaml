scenario: a
---
scenario: b
