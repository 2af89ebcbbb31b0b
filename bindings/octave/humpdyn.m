function varargout = humpdyn(varargin)
% HUMPDYN  Runs one humpdyn command in process and returns its results as a struct.
%
%   r = humpdyn(COMMAND, NAME, VALUE, ...)
%   [r, meta] = humpdyn(COMMAND, NAME, VALUE, ...)
%   v = humpdyn('version')     the library's version, e.g. '0.1.0'
%   c = humpdyn('commands')    the commands, a 1 x n cell array of char
%
%   COMMAND is one of simulate, poincare, phase, psp, comfort, classify, lyapunov,
%   floquet, continue, bifurcation, regions, map, basins, info. NAME is an option of the humpdyn program
%   without the leading '--' ('speed', 'samples_per_period' or 'samples-per-period')
%   or a config key 'SECTION.KEY' ('vehicle.ms'); `humpdyn COMMAND --help` and
%   `humpdyn help config` in a shell list them.
%   VALUE is a real scalar, a logical scalar (true / false) or a char row vector, in
%   the program's units (km/h, mm, percent). Defaults, checks and results are the
%   program's: r holds the numbers its CSV output would hold, bit for bit.
%
%   r has one field per CSV column of the program's output (a column vector of
%   double, NaN where the CSV field is empty; the text column motion as a cell
%   column of char), then one field per key,value row (a double or a char row).
%   Names that are not identifiers are mapped: characters other than A-Z a-z 0-9 _
%   become '_' ('vehicle.ms' -> vehicle_ms), an 'x' goes in front of a name that does
%   not start with a letter, names are cut to 63 characters, a repeated name gets
%   _2, _3, ... meta.names lists the program's names in the order of fieldnames(r);
%   meta also has command, ncolumns, nrows and warning.
%
%   Errors have the identifier humpdyn:badinput (a bad call, command, option or
%   value) or humpdyn:failed (the run failed), with the program's message. Warnings
%   (e.g. diverged sweep points) have the identifier humpdyn:warning.
%
%   Example:
%     r = humpdyn('poincare', 'speed', 60, 'transient', 200, 'record', 50);
%     plot(r.x_s, r.v_s, '.')
%     b = humpdyn('bifurcation', 'from', 40, 'to', 70, 'points', 301);
%     plot(b.value, b.x_s, '.', 'MarkerSize', 1)
%
%   See bindings/octave/README.md in the humpdyn sources.

  % This file holds the help text only: the function itself is humpdyn.mex, which
  % Octave and MATLAB call in preference to a .m file of the same name in the same
  % folder. Reaching this code means that the MEX file is missing there.
  error('humpdyn:nomex', ['humpdyn: the MEX file humpdyn.%s is not beside this ', ...
        'humpdyn.m (build it: make octave, or cmake --build BUILD --target humpdyn_octave)'], ...
        mexext());
end
