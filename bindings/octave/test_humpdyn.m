function nfail = test_humpdyn()
% TEST_HUMPDYN  Checks the MEX function humpdyn against the humpdyn CLI.
%
%   nfail = test_humpdyn()  runs every check, prints one line per check and returns the
%   number of failed checks (0: all passed). The CLI binary is $HUMPDYN (ctest sets it).
%
% What is compared against what:
%   - results: every field of humpdyn(COMMAND, ...) against the CSV that
%     `$HUMPDYN COMMAND --OPTION VALUE ... --out -` writes for the same options: the same
%     names in the same order, the same number of rows, every number exactly equal (==;
%     the CLI writes numbers that read back as the same double, and str2double reads
%     them), NaN exactly where the CLI leaves a field empty, text fields equal as strings;
%   - warnings: meta.warning against the CLI's stderr (its lines without "humpdyn: "),
%     and the warning raised (identifier humpdyn:warning, the CLI's text);
%   - errors: the identifier, and for the mistakes the CLI also sees (a bad value, an
%     unknown option or command, a run too large) the message equal to the CLI's own
%     error line on stderr without its "humpdyn: error: "; for the mistakes only a MEX
%     call can make (no command, a cell value, an odd number of arguments, ...) or that
%     only the binding refuses (out, force, design) the identifier humpdyn:badinput and a
%     message that names the offending argument;
%   - value classes: single, integer and logical values give the same run as their text.
% Every hostile call is followed by more calls, so a crash cannot go unnoticed; the last
% check repeats a run after all of them.

  cli = getenv('HUMPDYN');
  if isempty(cli)
    error('test_humpdyn: set HUMPDYN to the path of the humpdyn CLI');
  end
  where = which('humpdyn');
  if isempty(regexp(where, ['\.', mexext(), '$'], 'once'))
    error('test_humpdyn: humpdyn is %s, not the MEX file (humpdyn.%s)', where, mexext());
  end
  fprintf('testing %s against %s\n', where, cli);
  tmp = tempname();
  mkdir(tmp);
  cleanup = onCleanup(@() confirm_recursive_rmdir_off(tmp));
  nfail = 0;

  % ------------------------------------------------------------- results vs the CLI
  cases = {
    {'simulate', 'speed', 60, 'transient', 2, 'record', 3, 'samples_per_period', 20}
    {'simulate', 'speed', 45.5, 'transient', 1, 'record', 2, 'method', 'rk4', ...
     'steps-per-period', 100, 'vehicle.ms', 300}
    {'phase', 'speed', 58.6, 'transient', 5, 'record', 2}
    {'poincare', 'speed', 60, 'transient', 20, 'record', 20}
    {'poincare', 'speed', 58.6, 'height', 7, 'duty', 40, 'transient', 10, 'record', 10, ...
     'vehicle.tire_liftoff', true}
    {'psp', 'speed', 58.6, 'transient', 5, 'record', 10}
    {'comfort', 'speed', 50, 'transient', 5, 'record', 10}
    {'comfort', 'param', 'speed', 'from', 40, 'to', 50, 'points', 3, 'transient', 5, ...
     'record', 5}
    {'classify', 'speed', 60, 'transient', 20, 'record', 100}
    {'lyapunov', 'speed', 60, 'transient', 5, 'record', 20}
    {'lyapunov', 'speed', 60, 'transient', 5, 'record', 20, 'spectrum', true}
    {'floquet', 'speed', 60, 'transient', 50, 'period', 2}
    {'continue', 'from', 50, 'to', 52, 'points', 3}
    {'bifurcation', 'from', 40, 'to', 50, 'points', 5, 'transient', 5, 'record', 4}
    {'bifurcation', 'param', 'height', 'from', 3, 'to', 30, 'points', 2, 'transient', 5, ...
     'record', 3}
    {'map', 'from', 40, 'to', 50, 'points', 3, 'points2', 2, 'transient', 5, 'record', 20}
    {'regions', 'from', 40, 'to', 50, 'points', 3, 'transient', 5, 'record', 20}
    {'basins', 'speed', 50, 'points', 4, 'points2', 3, 'x_from', -0.02, 'x_to', 0.02, ...
     'y_from', -0.2, 'y_to', 0.2, 'transient', 400, 'record', 40}
    {'info', 'speed', 55, 'vehicle.ms', 300, 'road.keep', 'period'}
  };
  for i = 1:numel(cases)
    c = cases{i};
    words = [c(1), cli_words(c(2:end))];
    label = strjoin(words, ' ');
    [st, out, err] = run_cli(cli, tmp, words);
    if st ~= 0
      nfail = nfail + report(false, label, sprintf('the CLI failed (%d): %s', st, err));
      continue;
    end
    try
      % a warning (the bifurcation with diverging points) must not stop the test
      ws = warning('off', 'humpdyn:warning');
      [r, meta] = humpdyn(c{:});
      warning(ws);
    catch e
      warning(ws);
      nfail = nfail + report(false, label, ['humpdyn raised ', e.identifier, ': ', e.message]);
      continue;
    end
    [ok, why] = same_as_csv(r, meta, out);
    if ok
      % the CLI's stderr has its warnings (its progress bar is off with --quiet)
      [ok, why] = same_warning(meta.warning, err);
    end
    nfail = nfail + report(ok, label, why);
  end

  % ------------------------------------------------------- a warning goes out as one
  % (Octave prints it here: the next line of the log is that warning, on purpose)
  % at 50 km/h the 30 mm point diverges: the printed damper law c1 w + c2 w^2 leaves its
  % dissipative range, w blows up in finite time and the state passes its velocity bound
  div = {'bifurcation', 'param', 'height', 'from', 3, 'to', 30, 'points', 2, ...
         'transient', 5, 'record', 3};
  [~, ~, err] = run_cli(cli, tmp, [div(1), cli_words(div(2:end))]);
  want_msg = regexprep(strtrim(err), '^humpdyn: warning: ', '');
  lastwarn('');
  ws = warning('on', 'humpdyn:warning');
  humpdyn(div{:});
  [msg, id] = lastwarn();
  warning(ws);
  msg = regexprep(msg, '^humpdyn: ', ''); % Octave's prefix, as for errors
  nfail = nfail + report(strcmp(id, 'humpdyn:warning') && strcmp(msg, want_msg), ...
                         'bifurcation: diverged points give the CLI''s humpdyn:warning', ...
                         sprintf('lastwarn is [%s] %s; expected %s', id, msg, want_msg));
  % the same warning turned into an error leaves the function by a jump
  ws = warning('error', 'humpdyn:warning');
  [ok, why] = raises(div, 'humpdyn:warning', '');
  warning(ws);
  nfail = nfail + report(ok, 'warning(''error'', ''humpdyn:warning''): an error', why);

  % ------------------------------------------------------------- helpers version, commands
  [st, out] = run_cli(cli, tmp, {'--version'});
  v = humpdyn('version');
  nfail = nfail + report(st == 0 && strcmp(strtrim(out), ['humpdyn ', v]), ...
                         'version equals humpdyn --version', ['got ', v, ', CLI: ', out]);
  cmds = humpdyn('commands');
  want = {'simulate', 'poincare', 'phase', 'psp', 'comfort', 'classify', 'lyapunov', ...
          'bifurcation', 'regions', 'map', 'info'};
  nfail = nfail + report(iscellstr(cmds) && all(ismember(want, cmds)), ...
                         'commands lists the in-process commands', ...
                         sprintf('got %s', strjoin(cmds, ' ')));

  % -------------------------------------------------- errors the CLI also sees
  % {call, CLI words}: the message must be the CLI's error line
  cli_errors = {
    {{'poincare', 'speed', -5}, {'poincare', '--speed', '-5'}}
    {{'poincare', 'speed', NaN}, {'poincare', '--speed', 'nan'}}
    {{'poincare', 'speed', Inf}, {'poincare', '--speed', 'inf'}}
    {{'poincare', 'record', 2.5}, {'poincare', '--record', '2.5'}}
    {{'poincare', 'method', 'euler'}, {'poincare', '--method', 'euler'}}
    {{'poincare', 'vehicle.ms', 'abc'}, {'poincare', '--set', 'vehicle.ms=abc'}}
    {{'poincare', 'vehicle.nokey', 1}, {'poincare', '--set', 'vehicle.nokey=1'}}
    {{'poincare', 'bogus', 1}, {'poincare', '--bogus', '1'}}
    {{'frobnicate'}, {'frobnicate'}}
    {{'bifurcation', 'points', 1e12}, {'bifurcation', '--points', '1000000000000'}}
    {{'map', 'points', 1e7, 'points2', 1e5}, {'map', '--points', '10000000', '--points2', '100000'}}
    {{'bifurcation', 'points', 1e7}, {'bifurcation', '--points', '10000000'}}
    {{'simulate', 'record', 1e7}, {'simulate', '--record', '10000000'}}
    {{'poincare', 'transient', 1e300}, {'poincare', '--transient', '1.0000000000000001e+300'}}
  };
  for i = 1:numel(cli_errors)
    call = cli_errors{i}{1};
    words = cli_errors{i}{2};
    [st, ~, err] = run_cli(cli, tmp, words);
    lines = strsplit(strtrim(err), "\n");
    % the library's message is the CLI's error line without "humpdyn: error: "
    want_msg = regexprep(lines{end}, '^humpdyn: error: ', '');
    label = ['error: ', strjoin(words, ' ')];
    [ok, why] = raises(call, 'humpdyn:badinput', want_msg);
    if st ~= 2
      ok = false;
      why = sprintf('the CLI exited with %d, not 2', st);
    end
    nfail = nfail + report(ok, label, why);
  end

  % a run that fails (the CLI's exit status 1): humpdyn:failed with the message the CLI
  % gives when it writes to a file ("no output written"; to stdout it would say that the
  % output there is incomplete, which the binding never returns); 30 mm at 40 km/h blows
  % up (the damper law leaves its dissipative range, the state passes its velocity bound)
  words = {'simulate', '--height', '30', '--speed', '40', '--transient', '5', '--record', '2'};
  [st, ~, err] = run_cli(cli, tmp, words, fullfile(tmp, 'failed.csv'));
  lines = strsplit(strtrim(err), "\n");
  [ok, why] = raises({'simulate', 'height', 30, 'speed', 40, 'transient', 5, 'record', 2}, ...
                     'humpdyn:failed', regexprep(lines{end}, '^humpdyn: error: ', ''));
  if st ~= 1
    ok = false;
    why = sprintf('the CLI exited with %d, not 1', st);
  end
  nfail = nfail + report(ok, ['failed: ', strjoin(words, ' ')], why);

  % ------------------------- errors without a CLI counterpart: the MEX call, the binding
  % {call, a piece of the message}
  mex_errors = {
    {{}, 'no command'}
    {{5}, 'first argument'}
    {{{'poincare'}}, 'first argument'}
    {{''}, 'first argument'}
    {{['poin'; 'care']}, 'first argument'}
    {{'poincare', 'speed'}, 'option ''speed'' has no value'}
    {{'poincare', 'speed', 60, 'record'}, 'option ''record'' has no value'}
    {{'poincare', 'speed', 60, 7}, 'argument 4 has no value'}
    {{'poincare', 60, 'speed'}, 'argument 2'}
    {{'poincare', '', 60}, 'argument 2'}
    {{'poincare', ['spe', char(0), 'ed'], 60}, 'argument 2'}
    {{'poincare', 'speed', [50 60]}, 'option ''speed'': the value must be a scalar'}
    {{'poincare', 'speed', []}, 'option ''speed'': the value must be a scalar'}
    {{'poincare', 'speed', 60 + 1i}, 'option ''speed'': the value must be real'}
    {{'poincare', 'speed', {60}}, 'option ''speed'': the value must be a real scalar'}
    {{'poincare', 'speed', struct('v', 60)}, 'option ''speed'': the value must be a real scalar'}
    {{'poincare', 'speed', @sin}, 'option ''speed'': the value must be a real scalar'}
    {{'poincare', 'speed', sparse(60)}, 'option ''speed'': the value must be a real scalar'}
    {{'poincare', 'method', ['rk4'; 'rk4']}, 'option ''method'': a text value'}
    {{'poincare', 'method', ['rk', char(0), '4']}, 'option ''method'': a text value'}
    {{'poincare', 'out', 'x.csv'}, 'out'}
    {{'poincare', 'force', true}, 'force'}
    {{'design'}, 'design'}
    {{'version', 1}, 'no further arguments'}
  };
  for i = 1:numel(mex_errors)
    call = mex_errors{i}{1};
    piece = mex_errors{i}{2};
    [ok, why, e] = raises(call, 'humpdyn:badinput', '');
    if ok && isempty(strfind(e.message, piece))
      ok = false;
      why = sprintf('message "%s" lacks "%s"', e.message, piece);
    end
    nfail = nfail + report(ok, ['error: humpdyn(', describe(call), ')'], why);
  end
  % too many outputs
  try
    [a, b, c] = humpdyn('info'); %#ok<ASGLU>
    nfail = nfail + report(false, 'error: three outputs', 'no error');
  catch e
    nfail = nfail + report(strcmp(e.identifier, 'humpdyn:badinput'), ...
                           'error: three outputs', e.identifier);
  end

  % ------------------------------------- value classes: the same text, the same run
  % integer and single values give the text of their value, a logical 'true'/'false'
  a = humpdyn('poincare', 'speed', single(60), 'transient', uint8(20), 'record', int32(5), ...
              'vehicle.tire_liftoff', true, 'phase', 0.25);
  b = humpdyn('poincare', 'speed', '60', 'transient', '20', 'record', '5', ...
              'vehicle.tire_liftoff', 'true', 'phase', '0.25');
  nfail = nfail + report(isequal(a, b), ...
                         'single, integer and logical values equal their text', '');
  a = humpdyn('poincare', 'speed', 60, 'transient', int64(20), 'record', uint64(5));
  b = humpdyn('poincare', 'speed', 60, 'transient', 20, 'record', 5);
  nfail = nfail + report(isequal(a, b), 'int64 and uint64 values equal doubles', '');

  % ------------------------------------------------- still alive, still the same numbers
  r1 = humpdyn('poincare', 'speed', 60, 'transient', 20, 'record', 5);
  r2 = humpdyn('poincare', 'speed', 60, 'transient', 20, 'record', 5);
  nfail = nfail + report(isequal(r1, r2) && numel(r1.x_s) == 5, ...
                         'after the hostile calls: the same result twice', '');

  fprintf('%d check(s) failed\n', nfail);
end

% ----------------------------------------------------------------------- helpers

function confirm_recursive_rmdir_off(d)
  if exist('confirm_recursive_rmdir', 'builtin') || exist('confirm_recursive_rmdir', 'file')
    confirm_recursive_rmdir(false, 'local');
  end
  if exist(d, 'dir')
    rmdir(d, 's');
  end
end

function n = report(ok, label, why)
  if ok
    fprintf('ok    %s\n', label);
    n = 0;
  else
    fprintf('FAIL  %s: %s\n', label, why);
    n = 1;
  end
end

% The CLI's words for NAME, VALUE pairs: --name VALUE (numbers "%.17g", logicals
% true/false), config keys SECTION.KEY as --set SECTION.KEY=VALUE, a true flag alone.
function w = cli_words(pairs)
  w = {};
  for k = 1:2:numel(pairs)
    name = pairs{k};
    v = pairs{k + 1};
    if islogical(v)
      if v
        v = 'true';
      else
        v = 'false';
      end
    elseif isnumeric(v)
      v = sprintf('%.17g', v);
    end
    if any(name == '.')
      w = [w, {'--set', [name, '=', v]}]; %#ok<AGROW>
    elseif strcmp(name, 'spectrum') && strcmp(v, 'true')
      w = [w, {['--', name]}]; %#ok<AGROW>
    else
      w = [w, {['--', strrep(name, '_', '-')], v}]; %#ok<AGROW>
    end
  end
end

% Runs the CLI with `words` (no word needs quoting here but each is quoted anyway);
% --out OUTARG (default -, stdout) and --quiet are added for commands. Returns the exit
% status, stdout, stderr.
function [st, out, err] = run_cli(cli, tmp, words, outarg)
  if nargin < 4
    outarg = '-';
  end
  of = fullfile(tmp, 'out.txt');
  ef = fullfile(tmp, 'err.txt');
  extra = '';
  if ~isempty(words) && words{1}(1) ~= '-'
    extra = sprintf(' --out ''%s'' --quiet', outarg);
  end
  q = cellfun(@(s) ['''', s, ''''], words, 'UniformOutput', false);
  st = system(sprintf('''%s'' %s%s >''%s'' 2>''%s''', cli, strjoin(q, ' '), extra, of, ef));
  out = fileread(of);
  err = fileread(ef);
end

% The result r (with meta) against the CLI's CSV text.
function [ok, why] = same_as_csv(r, meta, csv)
  ok = false;
  lines = strsplit(csv, "\n");
  if ~isempty(lines) && isempty(lines{end})
    lines(end) = [];
  end
  header = strsplit(lines{1}, ',');
  rows = cellfun(@(l) strsplit(l, ',', 'CollapseDelimiters', false), lines(2:end), ...
                 'UniformOutput', false);
  f = fieldnames(r);
  if numel(f) ~= numel(meta.names)
    why = 'meta.names and fieldnames(r) differ in length';
    return;
  end
  if isequal(header, {'key', 'value'})
    % key,value rows: one scalar field per row
    names = cellfun(@(x) x{1}, rows, 'UniformOutput', false);
    values = cellfun(@(x) strjoin(x(2:end), ','), rows, 'UniformOutput', false);
    if meta.ncolumns ~= 0 || ~isequal(meta.names, names)
      why = sprintf('names %s, the CLI: %s', strjoin(meta.names, ' '), strjoin(names, ' '));
      return;
    end
    for k = 1:numel(names)
      v = r.(f{k});
      if ~strcmp(f{k}, field_of(names{k}))
        why = sprintf('key %s is field %s, expected %s', names{k}, f{k}, field_of(names{k}));
        return;
      end
      if ischar(v)
        good = strcmp(v, values{k});
      else
        good = isscalar(v) && isa(v, 'double') && same_number(v, values{k});
      end
      if ~good
        why = sprintf('%s: %s, the CLI: %s', names{k}, num2str(v, 17), values{k});
        return;
      end
    end
  else
    n = numel(rows);
    if meta.ncolumns ~= numel(header) || ~isequal(meta.names(1:numel(header)), header) || ...
        meta.nrows ~= n
      why = sprintf('columns %s (%d rows), the CLI: %s (%d rows)', ...
                    strjoin(meta.names, ' '), meta.nrows, lines{1}, n);
      return;
    end
    if n == 0
      why = 'the CLI wrote no rows: nothing compared';
      return;
    end
    for j = 1:numel(header)
      v = r.(f{j});
      text = cellfun(@(x) x{j}, rows, 'UniformOutput', false);
      if iscell(v)
        good = isequal(size(v), [n, 1]) && isequal(v(:)', text);
      else
        num = str2double(text);
        good = isa(v, 'double') && isequal(size(v), [n, 1]) && ...
               all(v(:)' == num | (isnan(v(:)') & isnan(num) & cellfun(@isempty, text)));
      end
      if ~good
        why = sprintf('column %s differs from the CLI''s', header{j});
        return;
      end
    end
  end
  ok = true;
  why = '';
end

function good = same_number(v, text)
  if isempty(text)
    good = isnan(v);
  else
    good = v == str2double(text);
  end
end

% The documented mapping of a CLI name onto a field name (no clash in these results).
function f = field_of(name)
  f = regexprep(name, '[^A-Za-z0-9_]', '_');
  if isempty(regexp(f, '^[A-Za-z]', 'once'))
    f = ['x', f];
  end
  f = f(1:min(end, 63));
end

% meta.warning against the CLI's stderr: the same lines, without "humpdyn: ".
function [ok, why] = same_warning(w, err)
  lines = strsplit(regexprep(strtrim(err), '(^|\n)humpdyn: ', '$1'), "\n");
  lines = lines(~cellfun(@isempty, lines));
  got = strsplit(strtrim(w), "\n");
  got = got(~cellfun(@isempty, got));
  ok = isequal(got, lines);
  why = sprintf('meta.warning [%s], the CLI''s stderr [%s]', w, strtrim(err));
end

% Calls humpdyn(call{:}); ok when it raises `id` (and, unless want_msg is empty, the
% message equal to want_msg).
function [ok, why, e] = raises(call, id, want_msg)
  e = [];
  try
    humpdyn(call{:});
    ok = false;
    why = 'no error';
    return;
  catch e
  end
  % Octave puts the function's name in front of a MEX file's message, MATLAB does not
  msg = regexprep(e.message, '^humpdyn: ', '');
  ok = strcmp(e.identifier, id) && (isempty(want_msg) || strcmp(msg, want_msg));
  why = sprintf('[%s] %s; expected [%s] %s', e.identifier, e.message, id, want_msg);
end

function s = describe(call)
  parts = cell(size(call));
  for k = 1:numel(call)
    v = call{k};
    if ischar(v) && size(v, 1) <= 1 && ~any(v == 0)
      parts{k} = ['''', v, ''''];
    else
      parts{k} = sprintf('<%s %s>', class(v), mat2str(size(v)));
    end
  end
  s = strjoin(parts, ', ');
end
