"""``ratmotion_report``: writes Table 1 and real PNG figures, refuses bad arguments."""

import struct

import numpy as np
import pytest

from ratmotion_ros.core import paper_example
from ratmotion_ros.core.maths.quaternion import unit_curve_derivatives
from ratmotion_ros.tools import report

PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'


def _png_size(path):
    data = path.read_bytes()
    assert data[:8] == PNG_SIGNATURE and data[12:16] == b'IHDR'
    return struct.unpack('>II', data[16:24]), len(data)


def test_quick_report_refuses_to_overwrite_then_forces(tmp_path, capsys):
    out = tmp_path / 'out'
    out.mkdir()
    (out / 'fig3.png').write_bytes(b'not a png')
    assert report.main([str(out), '--quick']) == 1
    err = capsys.readouterr().err
    assert err.startswith('ERROR: ') and 'fig3.png exists' in err and '--force' in err
    assert (out / 'fig3.png').read_bytes() == b'not a png'
    assert sorted(p.name for p in out.iterdir()) == ['fig3.png']

    assert report.main([str(out), '--quick', '--force']) == 0
    stdout = capsys.readouterr().out
    assert '| 1/4 | 3.51037e-06 |' in stdout
    for name in report.FIGURES:
        (width, height), size = _png_size(out / f'{name}.png')
        assert width > 200 and height > 100 and size > 5000, name
    text = (out / 'report.md').read_text()
    for name in report.FIGURES:
        assert f'![{name}]({name}.png)' in text and f'Fig. {name[-1]}.' in text
    assert text.count('\n| 1/2 |') == 2


def test_fresh_directory_is_created(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(report, 'write_report', lambda outdir, quick: calls.append(
        (outdir, quick)) or 'table')
    out = tmp_path / 'a' / 'b'
    assert report.main([str(out)]) == 0
    assert out.is_dir() and calls == [(out, False)]


@pytest.mark.parametrize('argv, match', [
    ([], 'the following arguments are required: outdir'),
    (['x', '--fast'], 'unrecognized arguments: --fast'),
])
def test_bad_arguments(argv, match, capsys):
    assert report.main(argv) == 1
    err = capsys.readouterr().err
    assert 'usage: ratmotion_report' in err and f'ERROR: {match}' in err


def test_outdir_that_is_a_file_or_cannot_be_made(tmp_path, capsys):
    blocker = tmp_path / 'file'
    blocker.write_text('x')
    assert report.main([str(blocker)]) == 1
    assert 'ERROR: ' in capsys.readouterr().err and blocker.read_text() == 'x'
    assert report.main([str(blocker / 'sub')]) == 1
    assert f'ERROR: cannot create {blocker / "sub"}' in capsys.readouterr().err


def test_write_failure_is_an_error(tmp_path, monkeypatch, capsys):
    def fail(outdir, quick):
        raise OSError('No space left on device')

    monkeypatch.setattr(report, 'write_report', fail)
    assert report.main([str(tmp_path)]) == 1
    assert capsys.readouterr().err == 'ERROR: No space left on device\n'


def test_table1_rows_reproduce_the_paper():
    rows = report.table1(paper_example.TABLE1[:2], 16)
    for row in rows:
        assert abs(row.g2 / row.published - 1.0) < 0.15
        assert row.c2 < row.g1
    markdown = report.table1_markdown(rows)
    assert markdown.splitlines()[2].startswith('| 1 | 4.19949e-03 |')


def test_unit_curve_derivatives_match_finite_differences():
    t = np.array([0.3, 2.0, 6.5])
    step = 1e-4
    unit = [unit_curve_derivatives(*paper_example.quaternion(x))[0]
            for x in (t - step, t, t + step)]
    q, d_q, dd_q = unit_curve_derivatives(*paper_example.quaternion(t))
    assert np.allclose(q, unit[1]) and np.allclose(np.linalg.norm(q, axis=1), 1.0)
    assert np.allclose(d_q, (unit[2] - unit[0]) / (2 * step), atol=1e-8)
    assert np.allclose(dd_q, (unit[2] - 2 * unit[1] + unit[0]) / step ** 2, atol=1e-6)
