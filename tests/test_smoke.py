import ballplate


def test_paper_example_plans():
    p = ballplate.plan((0.2, 0.3), 0.5235987755982988, 4, method="viviani", radius=0.2)
    assert abs(p.a - 0.149498926496) < 1e-8
