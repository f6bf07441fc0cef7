// The app version written beside every study event and export (package.json "version").
export const APP_VERSION = '0.1.0';
