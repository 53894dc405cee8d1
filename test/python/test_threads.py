"""register() releases the GIL: two threads register at once and get the sequential results."""
import threading
import time

import numpy as np

import pcl_pwclo


def _pairs(sequence):
    return [(sequence.scan(1), sequence.scan(0)), (sequence.scan(2), sequence.scan(1))]


def _run_threads(fns):
    results, errors = [None] * len(fns), []

    def run(k):
        try:
            results[k] = fns[k]()
        except BaseException as e:  # noqa: B902 (reported below)
            errors.append(e)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(len(fns))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=600)
    assert not any(t.is_alive() for t in threads), "a registering thread did not finish"
    assert not errors, errors
    return results


def test_two_threads_equal_sequential(sequence):
    pairs = _pairs(sequence)
    regs = [pcl_pwclo.Registration(threads=1), pcl_pwclo.Registration(threads=1)]
    sequential = [regs[k].register(*pairs[k]).transform for k in range(2)]
    concurrent = _run_threads([lambda k=k: regs[k].register(*pairs[k]).transform for k in range(2)])
    for k in range(2):
        np.testing.assert_array_equal(concurrent[k], sequential[k])


def test_shared_registration_serialises(sequence):
    """One object used by two threads at once registers one pair at a time (its mutex)."""
    pairs = _pairs(sequence)
    reg = pcl_pwclo.Registration(threads=1)
    sequential = [reg.register(*p).transform for p in pairs]
    concurrent = _run_threads([lambda p=p: reg.register(*p).transform for p in pairs])
    for k in range(2):
        np.testing.assert_array_equal(concurrent[k], sequential[k])


def test_python_runs_while_registering(reg, sequence):
    """Another Python thread keeps running during register() (it would stall with the GIL held)."""
    source, target = sequence.scan(1), sequence.scan(0)
    done = threading.Event()
    t = threading.Thread(target=lambda: (reg.register(source, target), done.set()))
    ticks = 0
    start = time.perf_counter()
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    elapsed = time.perf_counter() - start
    # with the GIL held, this loop would tick about once for the whole call
    assert ticks > 0.2 * elapsed / 0.001 and ticks > 20, (ticks, elapsed)
