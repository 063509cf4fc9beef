// The mock server's session orders (mock-server.js sessionOrder) against orders written out by
// hand, the same as tests/experiment/design/experiment_design_test.cc holds for experiment/design: the mock
// must give a participant the sessions in the order `plavis serve` gives them.
//
//   node tests/browser/mock-orders.test.js
'use strict';

const assert = require('assert/strict');
const {sessionOrder} = require('./mock-server');

// Participants 1, 2, … (index 0, 1, … in the mock), sessions 0 … n − 1, as strings of digits.
const orders = (order, n, count) => [...Array(count).keys()].map(
    (index) => sessionOrder(order, n, index).join(''));

// Three sessions (nil, natural, plf = 0, 1, 2).
assert.deepEqual(orders('fixed', 3, 4), ['012', '012', '012', '012']);
assert.deepEqual(orders('latin_square', 3, 4), ['012', '120', '201', '012']);
// Williams, odd n: the square of the first row 0 1 2 (0, 1, n − 1) and its mirror images;
// 2n = 6 orders, then participant 7 starts again.
assert.deepEqual(orders('williams', 3, 7), ['012', '120', '201', '210', '021', '102', '012']);
// Williams, even n = 4: first row 0 1 3 2, n orders; every session follows every other once.
assert.deepEqual(orders('williams', 4, 5), ['0132', '1203', '2310', '3021', '0132']);
// All 3! permutations in lexicographic order.
assert.deepEqual(orders('permutations', 3, 7), ['012', '021', '102', '120', '201', '210', '012']);
// The 24 of four sessions: the 7th (index 6) and the last.
assert.equal(sessionOrder('permutations', 4, 6).join(''), '1023');
assert.equal(sessionOrder('permutations', 4, 23).join(''), '3210');
assert.throws(() => sessionOrder('random', 3, 0), /order "random": expected one of/);
process.stderr.write('ok: mock session orders equal the orders written by hand\n');
