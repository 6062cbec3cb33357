a: &x [1, 2]
b: *x
? [complex]
: key
