a: &x [0,ÿÿÿÿb: *x
]
: key
